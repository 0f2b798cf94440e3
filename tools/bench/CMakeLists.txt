# tools/bench: benchmark programs (`locomanip bench <name>` runs `locomanip-bench-<name>`). See README.md.
if(NOT LOCOMANIP_BUILD_BENCH)
  return()
endif()

# locomanip-bench-ipc: our shared-memory channels against iceoryx 2.0.3 (optional: built without the reference if
# the iceoryx packages are missing, and says so in its output).
find_package(iceoryx_posh CONFIG QUIET)
add_executable(locomanip-bench-ipc ipc_bench_main.cpp ipc_bench_common.cpp ipc_bench_ours.cpp)
target_link_libraries(locomanip-bench-ipc PRIVATE locomanip_ipc locomanip_record Threads::Threads)
if(iceoryx_posh_FOUND)
  target_sources(locomanip-bench-ipc PRIVATE ipc_bench_iceoryx.cpp)
  target_link_libraries(locomanip-bench-ipc PRIVATE iceoryx_posh::iceoryx_posh)
  target_compile_definitions(locomanip-bench-ipc PRIVATE LOCOMANIP_BENCH_HAVE_ICEORYX=1)
else()
  message(STATUS "locomanip-bench-ipc: iceoryx_posh not found, building without the iceoryx reference")
  target_compile_definitions(locomanip-bench-ipc PRIVATE LOCOMANIP_BENCH_HAVE_ICEORYX=0)
endif()
locomanip_target_defaults(locomanip-bench-ipc)
install(TARGETS locomanip-bench-ipc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Smoke test: runs --quick --json and checks the keys; skips (exit 77) if iox-roudi cannot start.
if(LOCOMANIP_BUILD_TESTS)
  add_test(NAME Bench.IpcQuickPrintsJson
           COMMAND /bin/sh ${CMAKE_CURRENT_SOURCE_DIR}/ipc_bench_smoke.sh $<TARGET_FILE:locomanip-bench-ipc>)
  set_tests_properties(Bench.IpcQuickPrintsJson PROPERTIES LABELS bench TIMEOUT 600 SKIP_RETURN_CODE 77
                       RUN_SERIAL TRUE)
endif()

# locomanip-bench-json-codec: the recorder's hand-written message encoder against the same encoding through
# nlohmann-json, in one run (record/README.md, "JSON: one library"). The smoke test only checks that it runs.
add_executable(locomanip-bench-json-codec json_codec_bench_main.cpp)
target_link_libraries(locomanip-bench-json-codec PRIVATE locomanip_record)
locomanip_target_defaults(locomanip-bench-json-codec)
install(TARGETS locomanip-bench-json-codec RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LOCOMANIP_BUILD_TESTS)
  add_test(NAME Bench.JsonCodecRuns COMMAND locomanip-bench-json-codec --messages 3 --rounds 1)
  set_tests_properties(Bench.JsonCodecRuns PROPERTIES LABELS bench TIMEOUT 120)
endif()

# locomanip-bench-terrain: the rough-terrain campaign (README.md), one `locomanip run` per seeded episode; its plots
# come from locomanip-plot-terrain (plot_terrain.py, copied like tools/plot's script).
# What both campaign programs share to run `locomanip run`s as children (campaign_process.hpp), their job loop
# (campaign_jobs.hpp) and the result-record pieces they write alike (campaign_records.hpp).
add_library(locomanip_bench_campaign STATIC campaign_process.cpp campaign_jobs.cpp campaign_records.cpp)
target_include_directories(locomanip_bench_campaign PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_bench_campaign PUBLIC locomanip_tools_common locomanip_runtime locomanip_ipc)
locomanip_target_defaults(locomanip_bench_campaign)
add_library(locomanip_bench_terrain STATIC terrain_bench.cpp episode_statistics.cpp campaign_comparison.cpp
            terrain_campaign.cpp)
target_include_directories(locomanip_bench_terrain PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_bench_terrain PUBLIC locomanip_bench_campaign)
locomanip_target_defaults(locomanip_bench_terrain)
add_executable(locomanip-bench-terrain terrain_bench_main.cpp terrain_compare_command.cpp)
target_link_libraries(locomanip-bench-terrain PRIVATE locomanip_bench_terrain locomanip_bench_campaign locomanip_tools_common
                      locomanip_supervisor locomanip_ipc locomanip_version CLI11::CLI11)
locomanip_target_defaults(locomanip-bench-terrain)
install(TARGETS locomanip-bench-terrain RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(NOT DEFINED LOCOMANIP_PLOT_PYTHON)
  if(EXISTS /usr/bin/python3)
    set(default_python /usr/bin/python3)
  else()
    find_program(default_python NAMES python3)
  endif()
  set(LOCOMANIP_PLOT_PYTHON "${default_python}" CACHE FILEPATH "python3 with matplotlib for locomanip-plot")
endif()
configure_file(plot_terrain.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-plot-terrain @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-plot-terrain DESTINATION ${CMAKE_INSTALL_BINDIR})

# locomanip-bench-robustness: the robustness suites (config/robustness/README.md), one `locomanip run` per trial;
# pass/fail plots of the bisections from locomanip-plot-robustness (robustness_plot.py, copied like the above).
add_library(locomanip_bench_robustness STATIC robustness_suite.cpp robustness_results.cpp robustness_campaign.cpp)
target_include_directories(locomanip_bench_robustness PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_bench_robustness PUBLIC locomanip_bench_terrain locomanip_bench_campaign locomanip_config)
locomanip_target_defaults(locomanip_bench_robustness)
add_executable(locomanip-bench-robustness robustness_main.cpp)
target_link_libraries(locomanip-bench-robustness PRIVATE locomanip_bench_robustness locomanip_bench_campaign locomanip_tools_common
                      locomanip_supervisor locomanip_ipc locomanip_version CLI11::CLI11)
locomanip_target_defaults(locomanip-bench-robustness)
install(TARGETS locomanip-bench-robustness RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
configure_file(robustness_plot.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-plot-robustness @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-plot-robustness DESTINATION ${CMAKE_INSTALL_BINDIR})

# locomanip-bench-faults (`locomanip bench faults`): the fault matrix on the wall clock (faults.py, copied like the
# plots); the smoke test below runs two of its cases.
configure_file(faults.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-bench-faults @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-bench-faults DESTINATION ${CMAKE_INSTALL_BINDIR})
# locomanip-bench-rt (`locomanip bench rt`): real time under stress-ng load, with cyclictest as the reference (rt.py).
configure_file(rt.py ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-bench-rt @ONLY
               FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
install(PROGRAMS ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/locomanip-bench-rt DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LOCOMANIP_BUILD_TESTS)
  # Smoke (issue #19 point 6): two cases of the matrix on the wall clock, each reaching its defined state
  # (SETTLING after the estimator's SIGKILL and after the arm's CAN link is cut), and the JSON's schema. Alone
  # (RUN_SERIAL): a wall-clock stack under `ctest -j` load misses its rates and faults before the injection.
  add_test(NAME BenchFaults.SmokeTwoCasesReachTheirDefinedStatesAndTheJsonHasItsSchema
           COMMAND /bin/sh -c "$<TARGET_FILE_DIR:locomanip>/locomanip bench faults --only kill-estimator cut-can --dds-domain 230 --out ${CMAKE_BINARY_DIR}/tests/bench-faults-smoke --json > ${CMAKE_BINARY_DIR}/tests/bench-faults-smoke.json && ${LOCOMANIP_PLOT_PYTHON} -c \"import json,sys; d=json.load(open(sys.argv[1])); c=d['cases']; assert [x['name'] for x in c]==['kill-estimator','cut-can'], c; assert all(set(x)>={'name','defined_state','reached','ms_to_defined_state','fell'} and x['reached'] and x['defined_state']=='SETTLING' and x['ms_to_defined_state']>0 for x in c), c\" ${CMAKE_BINARY_DIR}/tests/bench-faults-smoke.json")
  set_tests_properties(BenchFaults.SmokeTwoCasesReachTheirDefinedStatesAndTheJsonHasItsSchema PROPERTIES
                       LABELS "bench;multiprocess" TIMEOUT 300 RUN_SERIAL TRUE)
  # Smoke (issue #22 point 1): `bench rt --quick` (30 s of wall-clock trotting beside stress-ng's CPU stressors and
  # cyclictest) writes its JSON with the keys the issue names, every process of the 500 Hz chain counted cycles, the
  # chain's end-to-end latency was measured and cyclictest ran. The goals are not asserted: they are measurements of
  # the machine (tools/bench/README.md), not behaviour. Alone (RUN_SERIAL), as the faults smoke.
  add_test(NAME BenchRt.SmokeQuickRunMeasuresEveryProcessAndTheChain
           COMMAND /bin/sh -c "$<TARGET_FILE_DIR:locomanip>/locomanip bench rt --quick --stressors cpu --dds-domain 231 --out ${CMAKE_BINARY_DIR}/tests/bench-rt-smoke --json > ${CMAKE_BINARY_DIR}/tests/bench-rt-smoke.json && ${LOCOMANIP_PLOT_PYTHON} -c \"import json,sys; d=json.load(open(sys.argv[1])); p=d['processes']; chain=['go2-driver','kinova-driver','estimator','controller']; assert all(n in p and p[n]['cycles']>0 and set(p[n])>={'p99_wake_us','misses','cycles'} for n in chain), p.keys(); assert d['end_to_end_samples'] and d['end_to_end_us_p99']>0, d; assert d['cyclictest_p99_us'] is not None and d['cyclictest_samples']>0, d; assert d['fell'] is not None and 'goals' in d, d\" ${CMAKE_BINARY_DIR}/tests/bench-rt-smoke.json")
  set_tests_properties(BenchRt.SmokeQuickRunMeasuresEveryProcessAndTheChain PROPERTIES
                       LABELS "bench;multiprocess" TIMEOUT 300 RUN_SERIAL TRUE)
endif()

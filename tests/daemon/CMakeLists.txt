add_executable(fake_process fake_process.cpp)
target_link_libraries(fake_process PRIVATE locomanip_runtime)
set_target_properties(fake_process PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
locomanip_target_defaults(fake_process)

locomanip_add_gtest(daemon_unit_test SOURCES safety_state_machine_test.cpp deployment_config_test.cpp
                    LIBS locomanip_supervisor)
# The preflight checks against each misconfiguration (fake sysfs/procfs, forked children with lowered limits).
locomanip_add_gtest(daemon_preflight_test SOURCES preflight_test.cpp LIBS locomanip_preflight locomanip_supervisor)
locomanip_add_gtest(daemon_clock_test SOURCES clock_test.cpp LIBS locomanip_runtime)
# The phase-locked loop of the 500 Hz chain and its wait on a shared-memory input.
locomanip_add_gtest(daemon_arrival_loop_test SOURCES arrival_loop_test.cpp LIBS locomanip_runtime)
# LOCOMANIP_DEMAND: a broken invariant aborts with its condition and message (a death test).
locomanip_add_gtest(daemon_demand_test SOURCES demand_test.cpp LIBS locomanip_runtime)
# The whole-run timing record of `locomanip bench rt` (histograms, misses, the JSON report, the loop feeding it).
locomanip_add_gtest(daemon_timing_record_test SOURCES timing_record_test.cpp LIBS locomanip_runtime
                    nlohmann_json::nlohmann_json)
locomanip_add_gtest(daemon_supervisor_test SOURCES supervisor_test.cpp systemd_test.cpp
                    LIBS locomanip_tools_common locomanip_supervisor LABELS integration TIMEOUT 600)
locomanip_add_gtest(daemon_black_box_test SOURCES black_box_test.cpp
                    LIBS locomanip_tools_common locomanip_supervisor locomanip_replay LABELS integration TIMEOUT 300)
add_dependencies(daemon_black_box_test fake_process locomanip locomanip-supervisor locomanip-log)
locomanip_add_gtest(daemon_run_test SOURCES run_command_test.cpp LIBS locomanip_tools_common
                    LABELS integration TIMEOUT 600)
add_dependencies(daemon_run_test fake_process locomanip locomanip-supervisor locomanip-clock)
add_dependencies(daemon_supervisor_test fake_process locomanip locomanip-supervisor locomanip-clock)

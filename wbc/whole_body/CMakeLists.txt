# The whole-body controller (paper Section III-B): library for tests and the benchmark, process locomanip-wbc.
add_library(locomanip_wbc_whole_body STATIC whole_body_controller.cpp plan_sampler.cpp input_log.cpp
                                            wbc_mode_machine.cpp settle_target.cpp
                                            arm_gravity_wrench.cpp wbc_model.cpp force_fallback.cpp)
target_include_directories(locomanip_wbc_whole_body PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_wbc_whole_body PUBLIC locomanip_model locomanip_ipc locomanip_wbc_qp locomanip_mpc)
locomanip_target_defaults(locomanip_wbc_whole_body)

# One cycle of the WBC process (wbc_cycle.hpp): the mode machine's actions and each mode's commands, for the
# process and its unit tests.
add_library(locomanip_wbc_cycle STATIC wbc_cycle.cpp)
target_include_directories(locomanip_wbc_cycle PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_wbc_cycle PUBLIC locomanip_wbc_whole_body locomanip_wbc_stand locomanip_runtime)
locomanip_target_defaults(locomanip_wbc_cycle)

add_executable(locomanip-wbc wbc_main.cpp)
target_link_libraries(locomanip-wbc PRIVATE locomanip_wbc_cycle locomanip_runtime
                                            locomanip_mpc_kinocentroidal CLI11::CLI11)
locomanip_target_defaults(locomanip-wbc)
install(TARGETS locomanip-wbc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# locomanip-bench-wbc (`locomanip bench wbc`): cycle time on a recorded trot (bench/bench_wbc.cpp).
add_executable(locomanip-bench-wbc bench/bench_wbc.cpp)
target_link_libraries(locomanip-bench-wbc PRIVATE locomanip_wbc_whole_body locomanip_record CLI11::CLI11)
target_compile_definitions(locomanip-bench-wbc PRIVATE LOCOMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
locomanip_target_defaults(locomanip-bench-wbc)
install(TARGETS locomanip-bench-wbc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(LOCOMANIP_BUILD_TESTS)
  # Smoke: records 5 s of trot through the real stack and prints the JSON keys the issue names (Debian's python3
  # parses it: LOCOMANIP_PLOT_PYTHON is defined later, by tools/bench, on a fresh configure).
  add_test(NAME Bench.WbcRecordsATrotAndPrintsCycleTimes
           COMMAND /bin/sh -c "$<TARGET_FILE:locomanip-bench-wbc> --record-s 5 --repeat 1 --json | python3 -c \"import json,sys; d=json.load(sys.stdin); assert all(d[k] > 0 and d['cold'][k] > 0 for k in ('p50_ms','p99_ms','max_ms')) and all(d[k] >= 0 for k in ('iterations_mean','iterations_max','failures')) and d['cycles'] > 0, d\"")
  set_tests_properties(Bench.WbcRecordsATrotAndPrintsCycleTimes PROPERTIES LABELS "bench;multiprocess" TIMEOUT 600)
endif()

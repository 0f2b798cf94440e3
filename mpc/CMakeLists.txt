# locomanip_mpc: the decomposition NMPC of Sambhus et al. (arXiv:2507.22042): the solver-independent problem
# (stage functions with exact derivatives, contact schedule, foothold planner, weights), the Ipopt reference
# solver, a closed-loop plant for tests and benchmarks, and the benchmark program. See mpc/README.md.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(locomanip_mpc
  src/arm_gravity.cpp
  src/robot.cpp
  src/gait.cpp
  src/config.cpp
  src/problem.cpp
  src/solution.cpp
  src/ipopt_driver.cpp
  src/ipopt_solver.cpp
  src/riccati_recursion.cpp
  src/riccati_solver.cpp
  src/kkt.cpp
  src/front_end.cpp
  src/velocity_integral.cpp
  src/plant.cpp
  src/closed_loop.cpp
  src/generated/srb_core_generated.cpp
  src/stage.cpp)
add_library(locomanip::mpc ALIAS locomanip_mpc)
target_include_directories(locomanip_mpc PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(locomanip_mpc PUBLIC locomanip_model locomanip_config Eigen3::Eigen PRIVATE PkgConfig::IPOPT)
locomanip_target_defaults(locomanip_mpc)
target_compile_definitions(locomanip_mpc PRIVATE
  LOCOMANIP_MPC_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/nmpc.yaml")

if(LOCOMANIP_BUILD_BENCH)
  add_executable(locomanip-bench-nmpc bench/bench_nmpc.cpp)
  target_link_libraries(locomanip-bench-nmpc PRIVATE locomanip_mpc locomanip_record)  # record/json.hpp: --json
  locomanip_target_defaults(locomanip-bench-nmpc)
  install(TARGETS locomanip-bench-nmpc)
endif()

# The NMPC process: estimate + arm.state + reference → "nmpc.plan" at 60 Hz (lockstep rank 2). See nmpc_main.cpp.
# The process side both NMPC executables share (inputs, health record, warm-start chain, plan header).
add_library(locomanip_mpc_process STATIC process/nmpc_process_io.cpp process/nmpc_command_line.cpp
            process/compute_latency.cpp)
target_link_libraries(locomanip_mpc_process PUBLIC locomanip_mpc locomanip_ipc locomanip_runtime)
target_include_directories(locomanip_mpc_process PUBLIC ${PROJECT_SOURCE_DIR})
locomanip_target_defaults(locomanip_mpc_process)
add_executable(locomanip-nmpc nmpc_main.cpp)
target_link_libraries(locomanip-nmpc PRIVATE locomanip_mpc_process)
locomanip_target_defaults(locomanip-nmpc)
install(TARGETS locomanip-nmpc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The kino-centroidal baseline NMPC (issue #7; mpc/kinocentroidal/README.md).
add_subdirectory(kinocentroidal)

# locomanip_wbc_qp: the dense QP solver of the whole-body controller (null-space Goldfarb–Idnani, warm start,
# no allocation in Solve). See wbc/qp/README.md.
add_library(locomanip_wbc_qp src/dense_qp.cpp)
add_library(locomanip::wbc_qp ALIAS locomanip_wbc_qp)
target_include_directories(locomanip_wbc_qp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(locomanip_wbc_qp PUBLIC Eigen3::Eigen)
locomanip_target_defaults(locomanip_wbc_qp)
# `#pragma omp simd` in the kernels (vectorised reductions); no OpenMP runtime is linked.
target_compile_options(locomanip_wbc_qp PRIVATE -fopenmp-simd)

# locomanip_wbc_qp_testing: what the tests and the benchmark share, never linked into the controller: the Ipopt
# reference solver (a TNLP on the same QpProblem) and the seeded generators of WBC-shaped and random QPs.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(locomanip_wbc_qp_testing STATIC testing/ipopt_qp.cpp testing/random_qp.cpp)
target_include_directories(locomanip_wbc_qp_testing PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(locomanip_wbc_qp_testing PUBLIC locomanip_wbc_qp PRIVATE PkgConfig::IPOPT)
locomanip_target_defaults(locomanip_wbc_qp_testing)

if(LOCOMANIP_BUILD_BENCH)
  add_executable(locomanip-bench-qp bench/bench_qp.cpp)
  find_package(nlohmann_json 3 REQUIRED)
  target_link_libraries(locomanip-bench-qp PRIVATE locomanip_wbc_qp_testing nlohmann_json::nlohmann_json)
  locomanip_target_defaults(locomanip-bench-qp)
endif()

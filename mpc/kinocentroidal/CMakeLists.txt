# locomanip_mpc_kinocentroidal: the kino-centroidal baseline NMPC (Sleiman et al., RA-L 2021, as the paper's Section
# IV-D compares against it): model with exact derivatives, NLP, Ipopt solver, front end, plan output; the process
# locomanip-nmpc-kinocentroidal. See README.md.
add_library(locomanip_mpc_kinocentroidal
  src/model.cpp
  src/config.cpp
  src/problem.cpp
  src/front_end.cpp
  src/ipopt_solver.cpp
  src/plan_output.cpp)
target_include_directories(locomanip_mpc_kinocentroidal PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(locomanip_mpc_kinocentroidal PUBLIC locomanip_mpc locomanip_model locomanip_config locomanip_ipc
                      Eigen3::Eigen PRIVATE PkgConfig::IPOPT)
locomanip_target_defaults(locomanip_mpc_kinocentroidal)
target_compile_definitions(locomanip_mpc_kinocentroidal PRIVATE
  LOCOMANIP_KINOCENTROIDAL_DEFAULT_CONFIG="${PROJECT_SOURCE_DIR}/config/kinocentroidal.yaml")

add_executable(locomanip-nmpc-kinocentroidal kinocentroidal_main.cpp)
target_link_libraries(locomanip-nmpc-kinocentroidal PRIVATE locomanip_mpc_kinocentroidal locomanip_mpc_process)
locomanip_target_defaults(locomanip-nmpc-kinocentroidal)
install(TARGETS locomanip-nmpc-kinocentroidal RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

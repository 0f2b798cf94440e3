# tools/sim: the MuJoCo simulator speaking the robot's wire protocols (locomanip-sim), its benchmark
# (locomanip-bench-sim) and the library both share (locomanip_sim, also linked by tests/tools/sim). See README.md.
find_package(mujoco REQUIRED)
find_package(ZLIB REQUIRED)
# EGL and OSMesa are dlopen()ed at run time (render.hpp says why): only their headers are needed here. GLFW (the
# viewer window) is linked; it loads libGL itself when a window is opened.
pkg_check_modules(SIM_GL REQUIRED egl osmesa)
pkg_check_modules(SIM_GLFW REQUIRED glfw3)

add_library(locomanip_sim STATIC
  scenario.cpp
  terrain.cpp
  scene.cpp
  objects.cpp
  physics.cpp
  leg_motors.cpp
  dds_bridge.cpp
  can_bridge.cpp
  truth.cpp
  evaluation.cpp
  lockstep_probe.cpp
  render.cpp
  simulator.cpp
  world/friction_draw.cpp
  world/actuator_dynamics.cpp
  world/link_model.cpp
  world/imu_noise.cpp
  world/encoder_noise.cpp
  world/world_summary.cpp)
target_include_directories(locomanip_sim PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(locomanip_sim PRIVATE ${SIM_GL_INCLUDE_DIRS})
target_link_libraries(locomanip_sim PUBLIC
  locomanip_model locomanip_go2_wire locomanip_kinova_can locomanip_runtime locomanip_config locomanip_ipc
  locomanip_record  # record/json.hpp: the summary is written with the one JSON library
  mujoco::mujoco
  PRIVATE ZLIB::ZLIB ${SIM_GLFW_LINK_LIBRARIES} ${CMAKE_DL_LIBS})
locomanip_target_defaults(locomanip_sim)

add_executable(locomanip-sim main.cpp)
target_link_libraries(locomanip-sim PRIVATE locomanip_sim CLI11::CLI11)
locomanip_target_defaults(locomanip-sim)

add_executable(locomanip-bench-sim bench_main.cpp)
target_link_libraries(locomanip-bench-sim PRIVATE locomanip_sim CLI11::CLI11)
locomanip_target_defaults(locomanip-bench-sim)

install(TARGETS locomanip-sim locomanip-bench-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
target_compile_definitions(locomanip-bench-sim PRIVATE LOCOMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

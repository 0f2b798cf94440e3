# drivers/teleop: locomanip-teleop, the writer of "reference" (scripted keyframes, a Linux joystick, the Go2
# wireless remote), and the library locomanip_teleop it shares with tests/drivers/teleop. See README.md.
add_library(locomanip_teleop STATIC
  script.cpp
  joystick_state.cpp
  joystick_mapping.cpp
  joystick_device.cpp
  go2_remote.cpp
  go2_remote_mapping.cpp)
target_include_directories(locomanip_teleop PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_teleop PUBLIC locomanip_config locomanip_ipc locomanip_runtime Threads::Threads)
locomanip_target_defaults(locomanip_teleop)

add_executable(locomanip-teleop teleop_main.cpp)
target_link_libraries(locomanip-teleop PRIVATE locomanip_teleop locomanip_runtime CLI11::CLI11)
# The shipped mappings (config/teleop/) are the defaults of --mapping.
target_compile_definitions(locomanip-teleop PRIVATE LOCOMANIP_TELEOP_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config/teleop")
locomanip_target_defaults(locomanip-teleop)
install(TARGETS locomanip-teleop RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# drivers/kinova: the Kinova actuator CAN protocol (PROTOCOL.md), its codec, transports (SocketCAN and the
# stand-in datagram link) and the master / emulator state machines. See README.md.
add_library(locomanip_kinova_can STATIC
  src/codec.cpp
  src/transport.cpp
  src/socketcan_transport.cpp
  src/datagram_transport.cpp
  src/arm_master.cpp
  src/actuator_emulator.cpp
  src/arm_state_output.cpp)
add_library(locomanip::kinova_can ALIAS locomanip_kinova_can)
# Headers are included as "drivers/kinova/<name>.hpp" from the repository root.
target_include_directories(locomanip_kinova_can PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
locomanip_target_defaults(locomanip_kinova_can)

# The driver process (the arm's CAN master).
add_executable(locomanip-kinova-driver driver_main.cpp)
target_link_libraries(locomanip-kinova-driver PRIVATE locomanip_kinova_can locomanip_runtime)
locomanip_target_defaults(locomanip-kinova-driver)
install(TARGETS locomanip-kinova-driver RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

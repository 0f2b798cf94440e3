# tools/replay: `locomanip replay` (locomanip-replay) plays a recording (tools/record) back into a stack on the
# lockstep clock and compares the controllers' new outputs with the recorded ones. See README.md.
if(NOT TARGET locomanip_record)
  return()
endif()

add_library(locomanip_replay STATIC recording.cpp compare.cpp replayer.cpp plan_validity.cpp)
target_include_directories(locomanip_replay PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_replay PUBLIC locomanip_record locomanip_supervisor locomanip_runtime locomanip_ipc
                                       PRIVATE locomanip_mpc)
locomanip_target_defaults(locomanip_replay)

add_executable(locomanip-replay replay_main.cpp)
target_link_libraries(locomanip-replay PRIVATE locomanip_replay CLI11::CLI11)
locomanip_target_defaults(locomanip-replay)

install(TARGETS locomanip-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

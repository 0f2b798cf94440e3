# Tests of tools/replay (hardware-in-loop replay): a short lockstep run of the full simulated stack is recorded
# (`locomanip run --record`), recorded again (determinism), replayed with the same code (bit-identical outputs) and
# with one controller gain changed (compare names the channel and field); damaged and foreign files are refused.
if(NOT TARGET locomanip-replay)
  return()
endif()

locomanip_add_gtest(replay_unit_test
  SOURCES replay_unit_test.cpp
  LIBS locomanip_replay)

locomanip_add_gtest(replay_process_test
  SOURCES replay_process_test.cpp
  LIBS locomanip_replay
  LABELS multiprocess
  TIMEOUT 300)
target_compile_definitions(replay_process_test PRIVATE LOCOMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The stack's own executables (simulator, drivers, teleop, estimator, NMPC, WBC) come from the full build; only the
# tools this test drives directly are dependencies here (so that building the test does not rebuild the stack).
add_dependencies(replay_process_test locomanip locomanip-supervisor locomanip-record locomanip-log locomanip-replay)

# A wall-clock recording (sim, drivers, stand controller; 4 s) replayed within the stated tolerance, and three
# controller changes (kp, stand-up time, no feed-forward) failing it (README.md, "Wall-clock recordings").
# About 8-25 s.
locomanip_add_gtest(replay_wall_test
  SOURCES wall_replay_test.cpp
  LIBS locomanip_replay
  LABELS multiprocess
  TIMEOUT 120)
target_compile_definitions(replay_wall_test PRIVATE LOCOMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(replay_wall_test locomanip locomanip-supervisor locomanip-record locomanip-log locomanip-replay)

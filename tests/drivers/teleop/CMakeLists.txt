# Tests of drivers/teleop: the script (interpolation, carry-over, configuration errors), the joystick (js_event state,
# the DualShock 4 mapping, the device reader on a stand-in FIFO fed real js_event bytes), the Go2 remote decoding
# (known byte patterns, garbage, staleness) in teleop_unit_test; locomanip-teleop as a process on the lockstep clock
# driven by the test, checked on the "reference" channel, in teleop_process_test. Both carry the label `teleop` (suites are named Teleop…, so
# `ctest -L teleop` or `ctest -R Teleop` picks them).
locomanip_add_gtest(teleop_unit_test
  SOURCES script_test.cpp joystick_test.cpp joystick_device_test.cpp go2_remote_test.cpp
  LIBS locomanip_teleop
  LABELS teleop)

locomanip_add_gtest(teleop_process_test
  SOURCES teleop_process_test.cpp
  LIBS locomanip_teleop locomanip_runtime locomanip_ipc
  LABELS teleop multiprocess
  TIMEOUT 240)
add_dependencies(teleop_process_test locomanip-teleop)

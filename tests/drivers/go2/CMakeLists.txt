# Go2 wire layer tests (drivers/go2). Unit tests run in one process; Go2TwoProcess forks go2_dds_echo, a helper
# that plays the simulator's side of the link (and injects impostor samples) from a second process.
idlc_generate(TARGET locomanip_go2_test_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/go2_test_types.idl)

add_executable(go2_dds_echo go2_dds_echo.cpp)
target_link_libraries(go2_dds_echo PRIVATE locomanip_go2_wire locomanip_go2_test_idl)
locomanip_target_defaults(go2_dds_echo)

locomanip_add_gtest(go2_wire_unit_test
  SOURCES crc_test.cpp layout_test.cpp frame_test.cpp
  LIBS locomanip_go2_wire)

# What the driver sends to the motors (lowcmd_output.hpp), decided directly.
locomanip_add_gtest(go2_lowcmd_output_test SOURCES lowcmd_output_test.cpp LIBS locomanip_go2_output)
locomanip_add_gtest(go2_answer_latency_test SOURCES answer_latency_test.cpp LIBS locomanip_runtime locomanip_ipc)

locomanip_add_gtest(go2_wire_dds_test
  SOURCES wire_types_test.cpp link_test.cpp
  LIBS locomanip_go2_wire locomanip_go2_test_idl)

locomanip_add_gtest(go2_two_process_test
  SOURCES two_process_test.cpp
  LIBS locomanip_go2_wire
  LABELS multiprocess
  TIMEOUT 120)
target_compile_definitions(go2_two_process_test PRIVATE GO2_DDS_ECHO_PATH="$<TARGET_FILE:go2_dds_echo>")
add_dependencies(go2_two_process_test go2_dds_echo)

# Allocation checks: this binary also interposes malloc/calloc/realloc/free to count C-level allocations
# (Cyclone's), on top of alloc_guard's operator-new counting.
locomanip_add_gtest(go2_no_alloc_test
  SOURCES no_alloc_test.cpp
  LIBS locomanip_go2_wire)

# The driver process itself (its output gate), against a test playing robot and stack.
locomanip_add_gtest(go2_driver_process_test
  SOURCES driver_process_test.cpp
  LIBS locomanip_go2_wire locomanip_runtime
  LABELS multiprocess
  TIMEOUT 120)
target_compile_definitions(go2_driver_process_test PRIVATE GO2_DDS_ECHO_PATH="$<TARGET_FILE:go2_dds_echo>")
add_dependencies(go2_driver_process_test locomanip-go2-driver go2_dds_echo)

# Who else writes rt/lowcmd: the driver's foreign-writer watch and its monitor thread (real DDS, one process).
locomanip_add_gtest(go2_foreign_writer_test
  SOURCES foreign_writer_watch_test.cpp
  LIBS locomanip_go2_wire)

# The same end to end: supervisor, simulator and driver on the wall clock, a second commander, the CLI (needs
# the daemon and tools components too).
if(TARGET locomanip-sim AND TARGET locomanip-supervisor AND TARGET locomanip_tools_common)
  locomanip_add_gtest(go2_foreign_commander_stack_test
    SOURCES foreign_commander_stack_test.cpp
    LIBS locomanip_tools_common locomanip_runtime
    LABELS integration multiprocess
    TIMEOUT 600)
  target_include_directories(go2_foreign_commander_stack_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
  target_compile_definitions(go2_foreign_commander_stack_test PRIVATE
                             GO2_DDS_ECHO_PATH="$<TARGET_FILE:go2_dds_echo>")
  add_dependencies(go2_foreign_commander_stack_test locomanip locomanip-supervisor locomanip-sim
                   locomanip-go2-driver go2_dds_echo)
endif()

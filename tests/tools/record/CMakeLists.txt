# Tests of tools/record: the recorder + log tool against a real publisher process (own stack per test). The
# library they are built on (MCAP, field tables, codec) is tested in tests/record.
if(NOT TARGET locomanip-record)
  return()
endif()

add_executable(record_test_publisher record_test_publisher.cpp)
target_link_libraries(record_test_publisher PRIVATE locomanip_ipc)
locomanip_target_defaults(record_test_publisher)
set_target_properties(record_test_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

locomanip_add_gtest(record_process_test
  SOURCES record_process_test.cpp
  LIBS locomanip_record locomanip_version
  LABELS multiprocess
  TIMEOUT 120)
add_dependencies(record_process_test locomanip-record locomanip-log locomanip record_test_publisher)

# Tests of record/: the MCAP writer/reader (round trip, truncation, corruption, foreign files), the field tables
# and JSON codec; and our files read by the MCAP project's own reader (mcap_reference/, README.md there).
if(NOT TARGET locomanip_record)
  return()
endif()

locomanip_add_gtest(record_unit_test
  SOURCES mcap_test.cpp codec_test.cpp json_number_test.cpp
  LIBS locomanip_record)

# Our files read by the MCAP project's own reader (mcap_reference/README.md): a recording and a black-box dump of
# a stack whose publisher puts every message type on a channel, checked by node + @mcap/core. Needs the
# supervisor and the recorder; fails (never skips) without node and `npm ci --prefix tests/record/mcap_reference`.
if(TARGET locomanip-supervisor AND TARGET locomanip-record AND TARGET locomanip_tools_common)
  add_executable(mcap_reference_publisher mcap_reference_publisher.cpp)
  target_link_libraries(mcap_reference_publisher PRIVATE locomanip_record locomanip_ipc)
  locomanip_target_defaults(mcap_reference_publisher)
  set_target_properties(mcap_reference_publisher PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)

  locomanip_add_gtest(record_mcap_reference_test
    SOURCES mcap_reference_test.cpp
    LIBS locomanip_record locomanip_tools_common
    LABELS integration
    TIMEOUT 180)
  target_include_directories(record_mcap_reference_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
  add_dependencies(record_mcap_reference_test mcap_reference_publisher fake_process locomanip-supervisor
                   locomanip-record)
endif()

# tools/record: the recorder (locomanip-record: record_main.cpp parses the options, recorder.cpp is its loop) and
# the log inspector (locomanip-log), over the recording library of record/. See README.md.
add_executable(locomanip-record record_main.cpp recorder.cpp)
target_link_libraries(locomanip-record PRIVATE locomanip_record locomanip_runtime locomanip_version CLI11::CLI11)
locomanip_target_defaults(locomanip-record)

add_executable(locomanip-log log_main.cpp)
target_link_libraries(locomanip-log PRIVATE locomanip_record CLI11::CLI11)
locomanip_target_defaults(locomanip-log)

install(TARGETS locomanip-record locomanip-log RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

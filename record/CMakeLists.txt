# record: the recording library (README.md): our MCAP writer and reader (from the public spec, zstd chunks), the
# field tables of every shared-memory message and their JSON codec and JSON Schema, and read-only taps on any
# channel of a stack. Used by the supervisor's black box (daemon/), the recorder and log tool (tools/record/) and
# the replay (tools/replay/). Depends on ipc/ only: no process runtime, no tools.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

add_library(locomanip_record STATIC
  crc32.cpp
  mcap_format.cpp
  mcap_writer.cpp
  mcap_reader.cpp
  json.cpp
  message_codec.cpp
  layout_registry.cpp
  layouts_system.cpp
  layouts_robot.cpp
  layouts_estimate.cpp
  layouts_plan.cpp
  channel_tap.cpp)
add_library(locomanip::record ALIAS locomanip_record)
target_include_directories(locomanip_record PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_record PUBLIC locomanip_ipc nlohmann_json::nlohmann_json PRIVATE PkgConfig::ZSTD)
locomanip_target_defaults(locomanip_record)

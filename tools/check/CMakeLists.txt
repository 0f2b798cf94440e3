# `locomanip check` (README.md): the deployment file and the DDS domain on top of the supervisor's own
# preflight checks (daemon/preflight/), and the report (table, JSON, exit code).
add_library(locomanip_check STATIC config_check.cpp dds_domain_check.cpp report.cpp check_runner.cpp
  process_args_check.cpp)
target_include_directories(locomanip_check PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_check PUBLIC locomanip_preflight locomanip_supervisor locomanip_go2_wire)
locomanip_target_defaults(locomanip_check)

# daemon: the process runtime every locomanip process links (runtime/) and the supervisor (supervisor/).
add_library(locomanip_runtime STATIC
  runtime/clock.cpp runtime/lockstep_clock.cpp runtime/health_publisher.cpp runtime/rt_setup.cpp runtime/log.cpp
  runtime/signals.cpp runtime/process_context.cpp runtime/stack_start.cpp runtime/timing_record.cpp)
add_library(locomanip::runtime ALIAS locomanip_runtime)
target_include_directories(locomanip_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_runtime PUBLIC locomanip_ipc CLI11::CLI11 Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json)
locomanip_target_defaults(locomanip_runtime)

# Preflight checks of the machine against a deployment (preflight/README.md): the supervisor runs those that need
# no DDS at start-up; `locomanip check` (tools/check/) adds the configuration and the DDS domain.
add_library(locomanip_preflight STATIC
  preflight/environment.cpp preflight/deployment_facts.cpp preflight/cpu_list.cpp preflight/rt_limits_check.cpp
  preflight/cpu_checks.cpp preflight/network_check.cpp preflight/can_check.cpp preflight/clock_check.cpp
  preflight/shm_check.cpp preflight/criticality.cpp preflight/startup_checks.cpp)
target_include_directories(locomanip_preflight PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_preflight PUBLIC locomanip_runtime)
locomanip_target_defaults(locomanip_preflight)

add_library(locomanip_supervisor STATIC
  supervisor/deployment_config.cpp supervisor/safety_state_machine.cpp supervisor/process_manager.cpp
  supervisor/systemd_notify.cpp supervisor/supervisor.cpp supervisor/black_box.cpp
  supervisor/process_command_line.cpp)
target_include_directories(locomanip_supervisor PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_supervisor PUBLIC locomanip_runtime locomanip_config locomanip_record PkgConfig::SYSTEMD
                      locomanip_preflight PRIVATE locomanip_version)
locomanip_target_defaults(locomanip_supervisor)

add_executable(locomanip-supervisor supervisor/main.cpp)
target_link_libraries(locomanip-supervisor PRIVATE locomanip_supervisor)
locomanip_target_defaults(locomanip-supervisor)

# A lockstep clock master for deployments without a simulator (tests, replay).
add_executable(locomanip-clock runtime/clock_master_main.cpp)
target_link_libraries(locomanip-clock PRIVATE locomanip_runtime)
locomanip_target_defaults(locomanip-clock)

install(TARGETS locomanip-supervisor locomanip-clock RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

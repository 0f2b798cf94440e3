# tools: the `locomanip` front command (cli/), shared CLI helpers (common/), benchmarks (bench/), simulator (sim/).
add_library(locomanip_tools_common STATIC common/stack_snapshot.cpp common/child_process.cpp common/install_paths.cpp
                                         common/scheduled_kill.cpp common/scheduled_stop.cpp
                                         common/world_option.cpp common/preset.cpp common/run_condition.cpp)
# The source tree, for FindDefaultConfig's out-of-tree-build fallback (install_paths.hpp).
set_source_files_properties(common/install_paths.cpp PROPERTIES COMPILE_DEFINITIONS
                            LOCOMANIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_include_directories(locomanip_tools_common PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(locomanip_tools_common PUBLIC locomanip_runtime locomanip_config locomanip_record)
locomanip_target_defaults(locomanip_tools_common)

add_executable(locomanip cli/main.cpp cli/health_command.cpp cli/operator_command.cpp cli/run_command.cpp
                         cli/check_command.cpp)
target_link_libraries(locomanip PRIVATE locomanip_tools_common locomanip_supervisor locomanip_check locomanip_version
                      CLI11::CLI11)
locomanip_target_defaults(locomanip)
install(TARGETS locomanip RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(sub check bench sim plot record replay)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

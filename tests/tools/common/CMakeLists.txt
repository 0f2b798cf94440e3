# Tests of tools/common: the shared helpers of the front command and the benches (world variations, presets, the
# condition of a run).
locomanip_add_gtest(tools_common_world_test SOURCES world_preset_test.cpp run_condition_test.cpp
                    LIBS locomanip_tools_common)
target_compile_definitions(tools_common_world_test PRIVATE LOCOMANIP_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
# The DDS domain locks (header-only: tests/support/dds_domain.hpp uses them in every build).
locomanip_add_gtest(tools_common_dds_domain_lock_test SOURCES dds_domain_lock_test.cpp)
# config/presets/robot_rt.yaml held to config/robot.yaml's real-time settings.
locomanip_add_gtest(tools_common_robot_rt_preset_test SOURCES robot_rt_preset_test.cpp
                    LIBS locomanip_tools_common locomanip_supervisor)
target_compile_definitions(tools_common_robot_rt_preset_test PRIVATE
                           LOCOMANIP_TEST_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
# `--stop PROCESS@T/D`: parse, per-seed spread, and the signals on a real child.
locomanip_add_gtest(tools_common_scheduled_stop_test SOURCES scheduled_stop_test.cpp LIBS locomanip_tools_common)

# `locomanip check` (tools/check/): the deployment file, the DDS domain (real Cyclone DDS, go2_dds_echo as the
# robot and as a second commander), the report, and the command end to end on config/sim.yaml.
if(TARGET locomanip_check AND TARGET go2_dds_echo)
  locomanip_add_gtest(tools_check_test SOURCES check_test.cpp LIBS locomanip_check locomanip_record
                      LABELS multiprocess TIMEOUT 120)
  target_compile_definitions(tools_check_test PRIVATE GO2_DDS_ECHO_PATH="$<TARGET_FILE:go2_dds_echo>")
  add_dependencies(tools_check_test locomanip go2_dds_echo)
  # Every process of the shipped deployments is started with --check-args: they must all be built.
  locomanip_add_gtest(tools_process_args_check_test SOURCES process_args_check_test.cpp LIBS locomanip_check
                      LABELS multiprocess TIMEOUT 120)
  add_dependencies(tools_process_args_check_test locomanip-go2-driver locomanip-kinova-driver locomanip-teleop
                   locomanip-estimator locomanip-nmpc locomanip-nmpc-kinocentroidal locomanip-wbc locomanip-stand
                   locomanip-sim)
endif()

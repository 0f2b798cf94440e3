locomanip_add_gtest(wbc_whole_body_test SOURCES whole_body_controller_test.cpp locomotion_wbc_test.cpp plan_sampler_test.cpp swing_planner_test.cpp input_log_test.cpp
                    wbc_mode_machine_test.cpp settle_target_test.cpp
                    LIBS locomanip_wbc_whole_body)

locomanip_add_gtest(wbc_whole_body_test SOURCES whole_body_controller_test.cpp locomotion_wbc_test.cpp plan_sampler_test.cpp swing_planner_test.cpp late_lift_off_test.cpp input_log_test.cpp
                    wbc_mode_machine_test.cpp settle_target_test.cpp force_fallback_test.cpp
                    LIBS locomanip_wbc_whole_body)

# locomanip-wbc refuses a bad --wbc-model / --arm-wrench before it starts, with exit code 2 and a message naming
# the option, the value and the allowed set (wbc/whole_body/wbc_model.hpp).
add_test(NAME Wbc.ProcessRefusesABadModelOrWrenchSourceNamingTheAllowedValues
         COMMAND /bin/sh -c "out=$($<TARGET_FILE:locomanip-wbc> --wbc-model bogus 2>&1); rc=$?; [ $rc -eq 2 ] && echo \"$out\" | grep -qF -e \"--wbc-model: 'bogus' is not one of full, locomotion\" && out=$($<TARGET_FILE:locomanip-wbc> --wbc-model locomotion --arm-wrench weight 2>&1); rc=$?; [ $rc -eq 2 ] && echo \"$out\" | grep -qF -e \"--arm-wrench: 'weight' is not one of plan, gravity, none\"")

# One cycle of the WBC process (wbc/whole_body/wbc_cycle.hpp), driven directly.
locomanip_add_gtest(wbc_cycle_test SOURCES wbc_cycle_test.cpp LIBS locomanip_wbc_cycle)

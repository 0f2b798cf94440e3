locomanip_add_gtest(ipc_channel_test SOURCES latest_channel_test.cpp ring_channel_test.cpp segment_test.cpp
                    mailbox_test.cpp slot_read_test.cpp LIBS locomanip_ipc)
locomanip_add_gtest(ipc_stress_test SOURCES cross_process_stress_test.cpp LIBS locomanip_ipc LABELS stress
                    TIMEOUT 600)

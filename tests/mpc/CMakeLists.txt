# Tests of mpc/: exact derivatives, problem sizes, open-loop optimality and feasibility with Ipopt, closed loop
# with the NMPC's own model as the plant, configuration loading.
locomanip_add_gtest(mpc_stage_derivatives_test SOURCES stage_derivatives_test.cpp LIBS locomanip_mpc)
locomanip_add_gtest(mpc_problem_test SOURCES problem_test.cpp LIBS locomanip_mpc locomanip_config)
# The front end's footholds about the whole-robot CoM (issue #7, the forward creep with the arm extended).
locomanip_add_gtest(mpc_front_end_test SOURCES front_end_test.cpp LIBS locomanip_mpc locomanip_config)
# The velocity integral both front ends apply to the command (issue #7: sustained unmodelled forces).
locomanip_add_gtest(mpc_velocity_integral_test SOURCES velocity_integral_test.cpp LIBS locomanip_mpc locomanip_config)
locomanip_add_gtest(mpc_open_loop_test SOURCES open_loop_test.cpp LIBS locomanip_mpc TIMEOUT 600)
locomanip_add_gtest(mpc_closed_loop_test SOURCES closed_loop_test.cpp LIBS locomanip_mpc LABELS slow TIMEOUT 1200)
# The estimator and NMPC processes in the full simulated chain (tests/mpc/nmpc_process_test.cpp).
locomanip_add_gtest(mpc_nmpc_process_test SOURCES nmpc_process_test.cpp
                    LIBS locomanip_tools_common locomanip_mpc locomanip_model locomanip_ipc
                    LABELS integration multiprocess TIMEOUT 1200)
add_dependencies(mpc_nmpc_process_test locomanip-supervisor locomanip-sim locomanip-go2-driver
                 locomanip-kinova-driver locomanip-stand locomanip-estimator locomanip-nmpc)
target_include_directories(mpc_nmpc_process_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
# The Riccati interior-point solver (issue #5): the recursion against a dense KKT solve; the solver against Ipopt
# on a closed-loop sequence (same solutions and active sets; not worse at the 10-iteration cap); no allocation.
locomanip_add_gtest(mpc_riccati_recursion_test SOURCES riccati_recursion_test.cpp LIBS locomanip_mpc)
locomanip_add_gtest(mpc_riccati_solver_test SOURCES riccati_solver_test.cpp LIBS locomanip_mpc TIMEOUT 300)
# The kino-centroidal baseline NMPC (mpc/kinocentroidal): model vs the full robot model and finite differences,
# config; standing and own-model closed loop with Ipopt; the full stack with `locomanip run --controller
# kinocentroidal`.
locomanip_add_gtest(mpc_kinocentroidal_model_test SOURCES kinocentroidal_model_test.cpp
                    LIBS locomanip_mpc_kinocentroidal locomanip_config)
locomanip_add_gtest(mpc_kinocentroidal_problem_test SOURCES kinocentroidal_problem_test.cpp
                    LIBS locomanip_mpc_kinocentroidal TIMEOUT 600)
locomanip_add_gtest(mpc_kinocentroidal_stack_test SOURCES kinocentroidal_stack_test.cpp
                    LIBS locomanip_tools_common locomanip_ipc LABELS integration multiprocess slow closedloop
                    TIMEOUT 900)
add_dependencies(mpc_kinocentroidal_stack_test locomanip locomanip-supervisor locomanip-sim locomanip-go2-driver
                 locomanip-kinova-driver locomanip-teleop locomanip-estimator locomanip-nmpc-kinocentroidal
                 locomanip-wbc)
target_include_directories(mpc_kinocentroidal_stack_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
# Compute latency of the lockstep world (config/world `compute:`): the solvers' modelled time and deadline, the
# process side's delay (mpc/process/compute_latency.hpp).
locomanip_add_gtest(mpc_compute_latency_test SOURCES compute_latency_test.cpp LIBS locomanip_mpc_process locomanip_config TIMEOUT 300)
# The NMPC processes' warm start, aligned with time across skipped and invalid cycles (mpc/process).
locomanip_add_gtest(mpc_warm_start_chain_test SOURCES warm_start_chain_test.cpp LIBS locomanip_mpc_process)
# The solvers' time cap (mpc/deadline_predictor.hpp).
locomanip_add_gtest(mpc_deadline_predictor_test SOURCES deadline_predictor_test.cpp LIBS locomanip_mpc)

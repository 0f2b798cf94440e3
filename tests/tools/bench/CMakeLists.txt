# Tests of tools/bench's terrain campaign (locomanip-bench-terrain): the process-free pieces in
# terrain_bench_unit_test; the smoke campaign on the real stack (2 seeds x 6 s on the lockstep clock, about 1-2 min)
# in terrain_bench_smoke_test, which exists only where the whole stack is built. DDS domains from 140 on (locomanip-bench-terrain locks each one it uses).
if(TARGET locomanip_bench_campaign)
  # The child-process handling both campaign programs share (campaign_process.hpp), on sh / sleep children.
  locomanip_add_gtest(campaign_process_test SOURCES campaign_process_test.cpp LIBS locomanip_bench_campaign)
  # Their job loop (campaign_jobs.hpp) with a scripted job source.
  locomanip_add_gtest(campaign_jobs_test SOURCES campaign_jobs_test.cpp LIBS locomanip_bench_campaign)
endif()
if(NOT TARGET locomanip_bench_terrain)
  return()
endif()
locomanip_add_gtest(terrain_bench_unit_test SOURCES terrain_bench_unit_test.cpp LIBS locomanip_bench_terrain locomanip_tools_common)
locomanip_add_gtest(episode_statistics_test SOURCES episode_statistics_test.cpp LIBS locomanip_bench_terrain locomanip_tools_common)
# Two campaigns of the same episodes, paired (campaign_comparison.hpp), and `locomanip-bench-terrain compare`.
locomanip_add_gtest(campaign_comparison_test SOURCES campaign_comparison_test.cpp LIBS locomanip_bench_terrain)
add_dependencies(campaign_comparison_test locomanip-bench-terrain)
# The run side (terrain_campaign.hpp): resume, names, the run command, the job source on a stand-in locomanip.
locomanip_add_gtest(terrain_campaign_test SOURCES terrain_campaign_test.cpp LIBS locomanip_bench_terrain)

set(stack locomanip locomanip-supervisor locomanip-sim locomanip-go2-driver locomanip-kinova-driver locomanip-teleop
    locomanip-estimator locomanip-nmpc locomanip-wbc)
set(have_stack TRUE)
foreach(t ${stack})
  if(NOT TARGET ${t})
    set(have_stack FALSE)
  endif()
endforeach()
if(have_stack)
  locomanip_add_gtest(terrain_bench_smoke_test
    SOURCES terrain_bench_smoke_test.cpp
    LIBS locomanip_bench_terrain
    LABELS multiprocess
    TIMEOUT 900)
  add_dependencies(terrain_bench_smoke_test locomanip-bench-terrain ${stack})
endif()

# The robustness runner (locomanip-bench-robustness): suite loader, criteria, bisection, lines and summary in
# robustness_unit_test; a tiny lockstep suite (one 1.5 s run and a 2-trial bisection, twice, about 30-60 s) in
# robustness_smoke_test. DDS domains 30-39 (the runner locks each one it uses).
if(TARGET locomanip_bench_robustness)
  locomanip_add_gtest(robustness_unit_test SOURCES robustness_unit_test.cpp LIBS locomanip_bench_robustness locomanip_sim)
  # The run side (robustness_campaign.hpp): next trials, the job source on a stand-in locomanip.
  locomanip_add_gtest(robustness_campaign_test SOURCES robustness_campaign_test.cpp LIBS locomanip_bench_robustness)
  if(have_stack)
    locomanip_add_gtest(robustness_smoke_test
      SOURCES robustness_smoke_test.cpp
      LIBS locomanip_bench_robustness
      LABELS multiprocess
      TIMEOUT 600)
    add_dependencies(robustness_smoke_test locomanip-bench-robustness ${stack})
  endif()
endif()

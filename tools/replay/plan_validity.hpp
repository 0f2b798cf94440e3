// The NMPC's plan validity in a stream of nmpc.plan messages: how many were valid and how often each
// mpc::SolveStatus occurred. `locomanip replay` prints it for the recorded and the replayed plans side by
// side, so that a wall-clock recording replayed on the lockstep clock (with the world's modelled compute
// latency) says whether the controller's solver, fed the very inputs of that run, would have produced valid
// plans: the question that separates a timing difference from a difference of the robot's state
// (tools/bench/README.md, "Lockstep vs wall").
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "tools/replay/recording.hpp"

namespace locomanip::replay {

struct PlanValidity {
  int plans = 0;
  int valid = 0;
  std::map<int, int> status_counts;  // mpc::SolveStatus value → count
  double mean_iterations = 0.0;
  double ValidFraction() const { return plans > 0 ? static_cast<double>(valid) / plans : 0.0; }
};

// Counts the messages of an nmpc.plan channel stamped within [from_ns, to_ns] (each exactly
// sizeof(ipc::NmpcPlan) bytes; others are skipped).
PlanValidity CountPlanValidity(const std::vector<RecordedMessage>& plans, int64_t from_ns = INT64_MIN,
                               int64_t to_ns = INT64_MAX);

// "plans 83, valid 12 (14.5 %), mean iterations 2.9, statuses time_capped:12 constraint_violation:71".
std::string Describe(const PlanValidity& v);

}  // namespace locomanip::replay

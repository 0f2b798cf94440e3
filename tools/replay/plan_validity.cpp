#include "tools/replay/plan_validity.hpp"

#include <cstdio>
#include <cstring>

#include "ipc/messages/plan.hpp"
#include "locomanip/mpc/solution.hpp"

namespace locomanip::replay {

PlanValidity CountPlanValidity(const std::vector<RecordedMessage>& plans, int64_t from_ns, int64_t to_ns) {
  PlanValidity v;
  double iterations = 0.0;
  for (const RecordedMessage& m : plans) {
    if (m.bytes.size() != sizeof(ipc::NmpcPlan) || m.stamp_ns < from_ns || m.stamp_ns > to_ns) continue;
    // Only the header fields are needed; copy them out of the byte string (no aliasing of a std::string).
    uint8_t status = 0, valid = 0;
    uint16_t iters = 0;
    std::memcpy(&status, m.bytes.data() + offsetof(ipc::NmpcPlan, status), sizeof status);
    std::memcpy(&valid, m.bytes.data() + offsetof(ipc::NmpcPlan, valid), sizeof valid);
    std::memcpy(&iters, m.bytes.data() + offsetof(ipc::NmpcPlan, iterations), sizeof iters);
    ++v.plans;
    v.valid += valid != 0 ? 1 : 0;
    ++v.status_counts[status];
    iterations += iters;
  }
  if (v.plans > 0) v.mean_iterations = iterations / v.plans;
  return v;
}

std::string Describe(const PlanValidity& v) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "plans %d, valid %d (%.1f %%), mean iterations %.2f, statuses", v.plans,
                v.valid, 100.0 * v.ValidFraction(), v.mean_iterations);
  std::string out = buf;
  for (const auto& [status, count] : v.status_counts) {
    out += ' ';
    out += mpc::ToString(static_cast<mpc::SolveStatus>(status));
    out += ':' + std::to_string(count);
  }
  return out;
}

}  // namespace locomanip::replay

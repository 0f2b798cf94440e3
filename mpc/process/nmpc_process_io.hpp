// The process side shared by both NMPC executables (locomanip-nmpc, mpc/nmpc_main.cpp, and the
// kino-centroidal baseline locomanip-nmpc-kinocentroidal, mpc/kinocentroidal/kinocentroidal_main.cpp): they
// read the same inputs, publish the same health record and the same plan header, and keep the same warm-start
// chain; only the formulation between "measurement" and "plan stages" differs.
//
// - NmpcInputs: the readers of "estimate", "arm.state", "reference" with their freshness checks, the health
//   inputs, the reference from its message (default when stale), the continuous yaw and the contact points
//   of the estimate.
// - NmpcSolveRecord: the health counters of the solves (the names tools and the supervisor read) and the
//   status text.
// - WarmStartChain: the next solve's warm start: the newest valid solution shifted by the sampling intervals
//   elapsed since its measurement (on the wall clock a solve that overruns its period skips a cycle, and a
//   one-stage shift would then start the next solve a stage behind time); cold after a horizon.
// - FillPlanHeader, FillPlanFootholds: the formulation-independent fields of ipc::NmpcPlan.
//
// RT class: construction allocates (channels, the Solution scratch); every per-cycle call is noexcept and
// allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/health_publisher.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/mpc/front_end.hpp"
#include "locomanip/mpc/solution.hpp"

namespace locomanip::mpc {

// The angle of `q` (mod 2π) closest to `near`: revolute joints are periodic, the reference is not.
double NearestAngle(double q, double near) noexcept;

class NmpcInputs {
 public:
  struct Timeouts {
    double estimate_ms = 20.0;    // older: no solve
    double arm_ms = 20.0;         // older: no solve
    double reference_ms = 500.0;  // older: the default reference (stand in place, arm in its carry pose)
  };
  // Declares health inputs 0..2 (estimate, arm.state, reference).
  NmpcInputs(const std::string& stack, runtime::HealthPublisher& health, const Timeouts& timeouts,
             const NmpcReference& default_reference);

  // Reads the inputs of the cycle at now_ns and records their freshness in the health record. false: nothing
  // new to plan from (a stale or unusable estimate, a stale arm state, or the estimate of the last solve);
  // counted in health counter kNoInputCounter, the status text says which. true: estimate(), arm() and
  // reference() are this cycle's, and yaw() is the estimate's yaw unwrapped next to the previous cycle's.
  bool Read(int64_t now_ns) noexcept;

  const ipc::BaseEstimate& estimate() const noexcept { return est_; }
  const ipc::ArmState& arm() const noexcept { return arm_; }
  const NmpcReference& reference() const noexcept { return ref_; }
  double yaw() const noexcept { return yaw_; }
  // Contact points of the estimate's feet (sphere centres − ρ e_z, world).
  FootPositions Feet(double foot_radius) const noexcept;

  static constexpr int kNoInputCounter = 6;

 private:
  runtime::HealthPublisher& health_;
  Timeouts timeouts_;
  NmpcReference default_reference_;
  ipc::LatestReader<ipc::BaseEstimate> estimate_in_;
  ipc::LatestReader<ipc::ArmState> arm_in_;
  ipc::LatestReader<ipc::Reference> reference_in_;
  ipc::BaseEstimate est_{};
  ipc::ArmState arm_{};
  ipc::Reference ref_msg_{};
  NmpcReference ref_;
  uint64_t last_estimate_seq_ = 0;
  uint64_t no_input_ = 0;
  double yaw_ = 0.0;
  bool have_yaw_ = false;
};

class NmpcSolveRecord {
 public:
  // Declares health counters 0..7 (solves, invalid_solves, late_solves, iterations_total, solve_p50_us,
  // solve_p99_us, no_input_cycles, iterations_max).
  explicit NmpcSolveRecord(runtime::HealthPublisher& health);
  // Counts a solve (one per cycle with input, solved or not) and writes the counters and the status text.
  void Record(const SolveInfo& info) noexcept;

 private:
  runtime::HealthPublisher& health_;
  uint64_t solves_ = 0, invalid_ = 0, late_ = 0, iterations_total_ = 0, iterations_max_ = 0;
  runtime::CycleStats solve_stats_;
};

// What seeds the next solve. kNewestValid: the newest valid solution only; after an invalid solve (a
// time-capped iterate that still violates the constraints) the next one starts from that older solution
// again, shifted. kNewestIterate: the newest finite iterate, valid or not, so that the iterations of
// successive cycles add up towards a feasible plan (a real-time-iteration scheme: Diehl et al., "Real-time
// optimization for large scale nonlinear processes", 2002). Plans are published as valid only on their own
// solve's merits either way.
enum class WarmStartSource : uint8_t { kNewestValid, kNewestIterate };

class WarmStartChain {
 public:
  WarmStartChain(const Dims& dims, double sampling_time,
                 WarmStartSource source = WarmStartSource::kNewestValid)
      : newest_(dims),
        shifted_{Solution(dims), Solution(dims)},
        horizon_(dims.N),
        sampling_time_(sampling_time),
        source_(source) {}
  // The warm start of a solve from the measurement at `time` (s): the newest seed (see WarmStartSource)
  // shifted by the whole sampling intervals since its own measurement, so its stages stay aligned with time
  // however many cycles were late, skipped or invalid in between; null (cold start) when there is none or it
  // is older than a horizon.
  const Solution* WarmFor(double time) noexcept;
  // After a solve from the measurement at `time` whose result is `solved`: a valid one always seeds later
  // solves; under kNewestIterate an invalid one with a finite iterate and duals does too.
  void Advance(const Solution& solved, bool valid, double time) noexcept;
  // Sampling intervals the last WarmFor shifted by (0: cold).
  int last_shift() const noexcept { return last_shift_; }

 private:
  Solution newest_;                  // the newest valid solution, as solved
  std::array<Solution, 2> shifted_;  // ping-pong buffers of the shift
  int horizon_;
  double sampling_time_;
  bool have_newest_ = false;
  double newest_time_ = 0.0;
  int last_shift_ = 0;
  WarmStartSource source_;
};

// Resets `plan` and fills what does not depend on the formulation: stamps, sizes, status, solve figures.
void FillPlanHeader(const ipc::BaseEstimate& est, double sampling_time, int horizon, const SolveInfo& info,
                    ipc::NmpcPlan& plan) noexcept;
// The next touchdown point and time (relative to `time`; +inf: none) of every foot.
void FillPlanFootholds(const FootPositions& footholds, const std::array<double, kNumFeet>& touchdown,
                       double time, ipc::NmpcPlan& plan) noexcept;

}  // namespace locomanip::mpc

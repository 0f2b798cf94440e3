// The WBC process's safety mode machine (locomanip-wbc), as a class with the lifecycle ros2_control made
// familiar: Configure, Activate, Update(inputs) → mode and actions, ReportQp, Deactivate. It decides only;
// the process carries out the actions (start the stand controller, reset the swings, start the settle) and
// computes the commands of the mode. Modes (wbc/README.md "Modes"):
//   waiting      not armed: nothing commanded beyond what the drivers' gate does (damping)
//   standing-up  armed: the stand controller raises the robot; it stays there while no fresh valid plan is
//   there tracking     standing, a fresh valid plan, a usable estimate and a measured arm: the QP tracks the
//   plan plan-hold    the newest valid plan is older than the plan timeout: keep tracking it while it is
//   usable
//                (younger than the hold time and inside its own horizon)
//   settling     the plan is no longer usable (the NMPC died, hangs, or keeps failing), or the QP failed
//                max_qp_failures times in a row while tracking: the QP finishes the swings in progress, puts
//                every foot down and brakes the trunk to a stand (settle_target.hpp), and holds that stand.
//                A cycle whose QP fails is commanded by the force fallback instead (force_fallback.hpp: the
//                settle's forces through the legs' Jacobian transpose), so a failing QP never ends a settle
//                mid-stride. Tracking resumes when every foot is down, the plans are steady again and the
//                last QP succeeded
//   safe-stance  the estimate is unusable or the arm is not measured; or, settling, the QP failed
//                max_qp_failures times in a row with every foot down and the trunk braked: the stand
//                controller brings every leg to the nominal stance; tracking resumes after the stance is
//                reached and the plans are steady (at start-up: a fresh plan)
//   damping      go2.state is stale: damping, never a stale command
// Why settling before the stand controller: mid-trot two feet are in the air and the trunk moves at the
// gait's speed; the stand controller's joint-space interpolation from there dropped the robot within ~150 ms
// of taking over (issue #19 point 5). The QP still has the estimate and the full-order model, so it lands the
// swing feet and stops the trunk itself. QP failures escalate the same way, tracking → settling → (every foot
// down) safe-stance: a 4.1 s NMPC stop once ended in five failed settle QPs in a row mid-stride and the stand
// controller rolled the robot over.
//
// RT class: Update and ReportQp are noexcept and allocation-free; Configure throws std::invalid_argument.
#pragma once

#include <cstdint>

namespace locomanip::wbc {

enum class WbcMode : uint8_t {
  kWaiting,
  kStandingUp,
  kTracking,
  kPlanHold,
  kSettling,
  kSafeStance,
  kDamping
};
const char* ToString(WbcMode m) noexcept;
// The modes in which the QP computes the leg torques (else the stand controller or damping does).
constexpr bool QpInCharge(WbcMode m) noexcept {
  return m == WbcMode::kTracking || m == WbcMode::kPlanHold || m == WbcMode::kSettling;
}

struct WbcModeConfig {
  int max_qp_failures = 5;  // consecutive failed QPs before the safe stance, ≥ 1
};

// What the process knows at the start of a cycle.
struct WbcModeInputs {
  bool state_fresh = false;     // go2.state is fresh
  bool armed = false;           // the supervisor's gate passes
  bool arm_fresh = false;       // arm.state is fresh and measured
  bool estimate_ok = false;     // the estimate is fresh and usable
  bool plan_fresh = false;      // the newest valid plan is younger than the plan timeout
  bool plan_usable = false;     // ... younger than the hold time and inside its horizon
  bool plan_steady = false;     // fresh, and the last few plans in a row were valid (a restarted NMPC's first
                                // solves may fail): the condition to give control back after a settle or the
                                // safe stance, so that the mode does not flap between the QP's two targets
  bool stance_reached = false;  // the stand controller stands (before this cycle's actions)
  bool settle_complete = false;  // settling: every foot is down (SettleTarget::AllStance)
  bool settle_at_rest = false;   // ... and the trunk has braked (SettleTarget::AtRest)
};

// What the process must do this cycle, in this order, before computing the mode's commands.
struct WbcModeActions {
  bool reset_stand = false;     // StandController::Reset
  bool start_stand_up = false;  // StandController::StartStandUp from the present joints
  bool reset_swing = false;     // SwingPlanner::Reset
  bool start_settle = false;    // SettleTarget::Start from the last tracked target
  bool qp_fallback = false;  // (ReportQp) settling and the QP failed: command the force fallback this cycle
};

struct WbcModeCounters {
  uint64_t plan_hold_cycles = 0;
  uint64_t settle_entries = 0;
  uint64_t safe_stance_entries = 0;
  uint64_t qp_failures = 0;
  uint64_t fallback_cycles = 0;  // settling cycles commanded by the force fallback
};

class WbcModeMachine {
 public:
  void Configure(const WbcModeConfig& config);
  // Inactive → waiting, with the counters kept. Update before Activate keeps the machine in waiting.
  void Activate() noexcept;
  void Deactivate() noexcept;

  // One cycle's decision; the mode afterwards is mode().
  WbcModeActions Update(const WbcModeInputs& in) noexcept;
  // The QP's outcome in a QP mode. Tracking or plan-hold: after max_qp_failures failures in a row, the
  // settle's actions. Settling: every failure asks for the force fallback; max_qp_failures in a row once the
  // settle is at rest (the last Update's settle_at_rest) give the safe stance's actions.
  WbcModeActions ReportQp(bool optimal) noexcept;

  WbcMode mode() const noexcept { return mode_; }
  int qp_failures_in_row() const noexcept { return qp_failures_in_row_; }
  const WbcModeCounters& counters() const noexcept { return counters_; }
  bool active() const noexcept { return active_; }

 private:
  void EnterSafeStance(WbcModeActions* a) noexcept;
  void EnterSettling(WbcModeActions* a) noexcept;

  WbcModeConfig config_;
  bool configured_ = false, active_ = false;
  WbcMode mode_ = WbcMode::kWaiting;
  int qp_failures_in_row_ = 0;
  bool settle_at_rest_ = false;  // the last Update's in.settle_at_rest
  WbcModeCounters counters_;
};

}  // namespace locomanip::wbc

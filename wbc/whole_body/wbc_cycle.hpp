// One 500 Hz cycle of the whole-body controller process (locomanip-wbc), without the process around it: what
// the process read this cycle in, the legs' and the arm's commands out. The modes are decided by
// WbcModeMachine (wbc_mode_machine.hpp); this class carries out the machine's actions and computes each
// mode's commands: the eq. (12) QP from the plan (tracking, plan-hold) or from the settle target (settling),
// the stand controller otherwise, damping while go2.state is stale. wbc_main.cpp is the glue: options,
// channels, health, log. Tests drive a cycle directly (tests/wbc/whole_body/wbc_cycle_test.cpp).
//
// Model/Data: the configuration and the models are fixed at construction; everything a cycle touches is
// preallocated there (the two 8.9 kB plans included).
//
// RT class: Step is noexcept and allocation-free (the input dump reserves its capacity at construction);
// the constructor throws with a clear message (a missing foot frame, a bad model).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "locomanip/model/description.hpp"
#include "locomanip/model/floating_arm.hpp"
#include "locomanip/mpc/gait.hpp"
#include "wbc/stand/stand_controller.hpp"
#include "wbc/whole_body/force_fallback.hpp"
#include "wbc/whole_body/input_log.hpp"
#include "wbc/whole_body/late_lift_off.hpp"
#include "wbc/whole_body/plan_sampler.hpp"
#include "wbc/whole_body/settle_target.hpp"
#include "wbc/whole_body/swing_planner.hpp"
#include "wbc/whole_body/wbc_mode_machine.hpp"
#include "wbc/whole_body/wbc_model.hpp"

namespace locomanip::wbc {

// Everything the process's options decide (locomanip-wbc --help says what each is).
struct WbcCycleConfig {
  double plan_timeout_ms = 60;  // newest valid plan older than this: plan-hold
  double plan_hold_ms = 300;    // a held plan is usable this long after its stamp (and within its horizon);
                                // also the reference's timeout for the gripper
  int resume_after_plans = 6;   // valid plans in a row before the QP takes over again
  int max_qp_failures = 5;
  double swing_height = 0.08;
  LateLiftOffConfig late_lift_off;  // contact feedback on swing onsets (late_lift_off.hpp); off by default
  double joint_kd = 0;  // joint damping the driver adds around the QP's joint velocities
  Eigen::Vector4d arm_kp =
      Eigen::Vector4d::Zero();  // arm joint PD around the plan's arm state (the baseline)
  Eigen::Vector4d arm_kd = Eigen::Vector4d::Zero();
  double settle_arm_kp = 30.0, settle_arm_kd = 3.0;  // settling: least arm gains around the last plan's arm
  SettleConfig settle;
  ForceFallbackConfig fallback;  // settling cycles whose QP failed (friction from the NMPC config)
  bool fail_settle_qp = false;  // fault injection (--inject-qp-failure settling): every settling QP counts as
                                // failed, so that tests and bench faults can drive the force fallback
  WbcConfig qp;  // gains and weights of eq. (12); friction and fz_max from the NMPC config
  StandConfig stand;
  WbcModel model = WbcModel::kFull;
  ArmWrenchSource arm_wrench = ArmWrenchSource::kPlan;
  int dump_capacity = 0;  // QP-input records kept for --dump-inputs (0: none)
};

// What the process read this cycle: the messages and their freshness (ipc::LatestReader::Check), and the
// supervisor's gate. The glue reads nmpc.plan into plan_buffer().
struct WbcCycleInputs {
  ipc::Go2State state{};
  ipc::ArmState arm{};
  ipc::BaseEstimate estimate{};
  ipc::Reference reference{};
  ipc::Freshness state_freshness = ipc::Freshness::kNoData;
  ipc::Freshness arm_freshness = ipc::Freshness::kNoData;
  ipc::Freshness estimate_freshness = ipc::Freshness::kNoData;
  ipc::Freshness plan_freshness = ipc::Freshness::kNoData;
  ipc::Freshness reference_freshness = ipc::Freshness::kNoData;
  bool armed = false;
};

// A cycle's result: the commands to publish, and what the glue logs and reports.
struct WbcCycleOutput {
  ipc::Go2Command legs{};
  ipc::ArmCommand arm{};
  // arm.state counts as stale while not every joint has answered (its zeros are no measurement).
  ipc::Freshness arm_freshness = ipc::Freshness::kNoData;
  WbcMode mode = WbcMode::kWaiting;
  bool mode_changed = false;  // log the new mode with plan_age_ms and the QP failures in a row
  double plan_age_ms = -1;    // -1: no plan yet
  int qp_failures_in_row = 0;
  bool trace = false;            // every 250th tracking cycle: log the QP's errors
  const char* status_text = "";  // the health record's status
};

struct WbcCycleCounters {
  uint64_t qp_solves = 0;
  uint64_t invalid_plans = 0;
  uint64_t qp_iterations_max = 0;
  uint64_t late_lift_offs = 0;  // swing onsets held back by LateLiftOff
};

class WbcCycle {
 public:
  // description: the robot as built (the world's arm armature applied); period_ns: the loop period (the
  // joint-velocity target integrates the QP's accelerations over it).
  WbcCycle(const model::RobotDescription& description, const mpc::GaitSchedule& schedule,
           const Eigen::Vector3d& p_TC_T, double foot_radius, const WbcCycleConfig& config,
           int64_t period_ns);

  WbcCycleInputs& inputs() noexcept { return inputs_; }
  ipc::NmpcPlan* plan_buffer() noexcept { return plan_read_.get(); }

  void Activate() noexcept { machine_.Activate(); }
  void Deactivate() noexcept { machine_.Deactivate(); }
  // One cycle at `now_ns` from inputs(). @realtime
  WbcCycleOutput& Step(int64_t now_ns) noexcept;  // non-const: Publish stamps the commands' headers

  WbcMode mode() const noexcept { return machine_.mode(); }
  const WbcModeCounters& mode_counters() const noexcept { return machine_.counters(); }
  const WbcCycleCounters& counters() const noexcept { return counters_; }
  const WbcOutput& qp_output() const noexcept { return out_; }
  const std::vector<WbcInputRecord>& dump() const noexcept { return dump_; }
  int qp_model_dof() const noexcept { return config_.model == WbcModel::kFull ? 22 : 18; }
  std::string Describe() const { return qp_.Describe(); }

 private:
  void ReadPlan() noexcept;
  WbcModeInputs ModeInputs(int64_t now_ns, ipc::Freshness arm_freshness) noexcept;
  void CarryOut(const WbcModeActions& a, int64_t now_ns) noexcept;
  void MeasureForSettle() noexcept;
  void ComputeQp(int64_t now_ns) noexcept;
  void FillCommands(int64_t now_ns, ipc::Freshness arm_freshness) noexcept;

  WbcCycleConfig config_;
  int64_t period_ns_;
  mpc::GaitSchedule schedule_;
  model::Model<double, 16> robot_;
  double foot_radius_;
  Eigen::Vector4d arm_effort_;
  WbcModelQp qp_;
  StandController stand_;
  SwingPlanner swing_;
  LateLiftOff late_lift_off_;
  SettleTarget settle_;
  ForceFallback fallback_;
  WbcModeMachine machine_;
  model::Data<double, 16> com_data_;

  WbcCycleInputs inputs_;
  std::unique_ptr<ipc::NmpcPlan> plan_read_ = std::make_unique<ipc::NmpcPlan>();
  std::unique_ptr<ipc::NmpcPlan> plan_ = std::make_unique<ipc::NmpcPlan>();
  bool have_plan_ = false;
  uint64_t last_plan_seq_ = 0;
  int valid_in_a_row_ = 0;  // consecutive valid plans while fresh (WbcModeInputs::plan_steady)
  int64_t plan_age_ns_ = 0;

  WbcInput in_;
  WbcOutput out_;
  PlanSample target_;  // this cycle's QP target; at a settle's start, the last tracked one
  std::array<SwingSample, 4> swing_sample_{};
  std::array<Eigen::Vector3d, 4> feet_ = ZeroFeet(), footholds_ = ZeroFeet();
  Eigen::Vector4d arm_torque_ = Eigen::Vector4d::Zero();
  SettleMeasurement settle_now_;
  WbcMode logged_mode_ = WbcMode::kWaiting;
  uint64_t trace_counter_ = 0;
  WbcCycleCounters counters_;
  std::vector<WbcInputRecord> dump_;
  WbcCycleOutput result_;
};

}  // namespace locomanip::wbc

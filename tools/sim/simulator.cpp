#include "tools/sim/simulator.hpp"

#include <thread>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/cycle_stats.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/log.hpp"
#include "daemon/runtime/stack_start.hpp"
#include "locomanip/model/description.hpp"
#include "tools/sim/evaluation.hpp"
#include "tools/sim/lockstep_probe.hpp"
#include "tools/sim/scenario.hpp"
#include "tools/sim/world/actuator_dynamics.hpp"
#include "tools/sim/world/friction_draw.hpp"
#include "tools/sim/world/world_summary.hpp"

namespace locomanip::sim {
namespace {

enum HealthCounter : int {
  kLowCmdAccepted,
  kLowCmdRejected,
  kLockstepCmdTimeouts,
  kDampingEvents,
  kCanFramesReceived,
  kArmWatchdogTrips,
  kLowStatePublished,
  kEvictions,
};

// Sum of the pushes active at time t (start ≤ t < start + duration), per application point.
void ActivePushes(const Scenario& s, int64_t t_ns, std::array<double, 3>* trunk, std::array<double, 3>* ee) {
  *trunk = {0, 0, 0};
  *ee = {0, 0, 0};
  const double t = static_cast<double>(t_ns) * 1e-9;
  for (const PushSpec& p : s.pushes) {
    if (t < p.start_s || t >= p.start_s + p.duration_s) continue;
    std::array<double, 3>& f = p.point == PushPoint::kTrunk ? *trunk : *ee;
    for (std::size_t i = 0; i < 3; ++i) f[i] += p.force_n[i];
  }
}

// The world's simulator-side models, set up on the constructed physics and bridges (each one only when the
// world enables it, so the ideal world runs exactly the pre-world code path).
struct WorldModels {
  std::optional<world::FrictionDraw> frictions;
  std::optional<world::ActuatorDynamics> actuators;
};

WorldModels SetUpWorld(const config::WorldSpec& w, const model::RobotDescription& description, uint64_t seed,
                       double dt_s, Physics* physics, DdsBridge* dds, CanBridge* can) {
  WorldModels m;
  if (w.terrain.friction_range) {
    m.frictions = world::DrawFrictions(*w.terrain.friction_range, seed, physics->scene().blocks.size());
    physics->ApplyTerrainFriction(*m.frictions);
  }
  const config::Go2ActuatorSpec& g = w.actuators.go2;
  if (g.torque_speed_envelope || g.torque_time_constant_ms > 0) {
    world::ActuatorDynamicsConfig c;
    for (int i = 0; i < kLegs; ++i) {
      const auto k = static_cast<std::size_t>(i);
      c.peak_torque[k] = physics->leg_torque_limit(i);
      c.max_velocity[k] =
          description.bodies.at(static_cast<std::size_t>(description.leg_joint_bodies[k])).joint.velocity;
    }
    c.envelope = g.torque_speed_envelope;
    c.knee_fraction = g.envelope_knee_fraction;
    c.time_constant_s = g.torque_time_constant_ms * 1e-3;
    c.dt_s = dt_s;
    m.actuators.emplace(c);
  }
  const config::SensorSpec& s = w.sensors;
  if (s.imu.enabled() || s.leg_encoders.enabled() || s.foot_force_noise > 0 || s.lowstate_link.enabled())
    dds->EnableWorld(s, seed, dt_s);
  if (s.arm_encoders.enabled() || s.arm_link.enabled() || w.actuators.arm.command_delay_ms > 0)
    can->EnableWorld(s.arm_encoders, s.arm_link, w.actuators.arm.command_delay_ms, seed);
  return m;
}

// bench terrain --repeats: the same terrain from a start a millimetre and a fraction of a degree away, so
// that an outcome is not one floating-point path (tools/bench/episode_statistics.hpp).
void ApplyInitialPerturbation(const std::array<double, 5>& d, InitialSpec* initial) {
  initial->base_xy_m[0] += d[0];
  initial->base_xy_m[1] += d[1];
  for (int i = 0; i < 3; ++i)
    initial->base_rpy_rad[static_cast<std::size_t>(i)] += d[static_cast<std::size_t>(2 + i)];
}

// What a run is made of, read and checked before anything starts.
struct SimInputs {
  Scenario scenario;
  model::RobotDescription description;
  config::WorldSpec world_spec;  // built-in: the ideal world
  uint64_t seed = 0;
  double duration_s = 0;  // 0 = until SIGTERM
};

// The world, the scenario, the robot and the options that the loop relies on. Prints the error and returns
// false on a configuration error (exit 2).
bool LoadInputs(const SimOptions& opt, SimInputs* in) {
  try {
    if (!opt.world_path.empty()) in->world_spec = config::LoadWorld(opt.world_path);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip-sim: world error: %s\n", e.what());
    return false;
  }
  try {
    if (!opt.scenario_path.empty()) in->scenario = LoadScenario(opt.scenario_path);
    ApplyInitialPerturbation(opt.initial_perturbation, &in->scenario.initial);
    in->description = model::LoadRobotDescription(
        opt.robot_path.empty() ? model::DefaultRobotDescriptionPath() : opt.robot_path);
    // The robot as built, as the controllers load it (model::SetArmArmature): the MJCF is generated with it.
    if (in->world_spec.actuators.arm.armature)
      model::SetArmArmature(in->description, *in->world_spec.actuators.arm.armature);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip-sim: scenario error: %s\n", e.what());
    return false;
  } catch (const model::DescriptionError& e) {
    std::fprintf(stderr, "locomanip-sim: robot description error: %s\n", e.what());
    return false;
  }
  if (opt.process.rate_hz < 1000.0) {
    std::fprintf(stderr, "locomanip-sim: --rate %g Hz: the physics rate must be at least 1000 Hz\n",
                 opt.process.rate_hz);
    return false;
  }
  if (opt.lowstate_every < 1) {
    std::fprintf(stderr, "locomanip-sim: --lowstate-every must be >= 1\n");
    return false;
  }
  in->seed = opt.seed ? *opt.seed : in->scenario.seed.value_or(0);
  // --duration wins over the scenario's duration_s; 0 (either) = until SIGTERM.
  in->duration_s = opt.duration_s ? *opt.duration_s : in->scenario.duration_s.value_or(0.0);
  return true;
}

LegMotorConfig LegConfig(const SimOptions& opt, const Physics& physics, const config::WorldSpec& world) {
  LegMotorConfig c;
  c.timeout_ns = opt.command_timeout_ns;
  c.damping_kd = opt.damping_kd;
  for (int i = 0; i < kLegs; ++i) c.torque_limit[static_cast<std::size_t>(i)] = physics.leg_torque_limit(i);
  c.command_delay_ns = std::llround(world.actuators.go2.command_delay_ms * 1e6);
  return c;
}

CanBridgeConfig CanConfig(const SimOptions& opt, const std::string& stack) {
  CanBridgeConfig c;
  c.link = opt.can_link.empty() ? "arm-" + stack : opt.can_link;
  c.dir = opt.can_dir;
  return c;
}

// Commanded vs achieved motion and the planner's solves (evaluation.hpp): storage reserved here for the run's
// length (the duration, else the lockstep stop time, else default_capacity_s).
EvaluationConfig EvalConfig(const SimOptions& opt, double duration_s, bool lockstep) {
  EvaluationConfig c;
  c.reference_timeout_ns = static_cast<int64_t>(std::llround(opt.reference_timeout_s * 1e9));
  c.expected_duration_s = duration_s > 0 ? duration_s : (lockstep ? opt.process.lockstep_stop_at_s : 0.0);
  if (c.expected_duration_s > 0) c.expected_duration_s += 1.0;
  return c;
}

// One run of the simulator: the world and the bridges, built in this order in the constructor, then the
// start (WaitForStart), the loop (Run: see simulator.hpp for the step) and the summary (WriteSummary).
class Simulation {
 public:
  Simulation(const SimOptions& opt, const SimInputs& in, runtime::ProcessContext& ctx)
      : opt_(opt),
        in_(in),
        lockstep_(ctx.lockstep()),
        dt_ns_(ctx.period_ns()),
        health_(ctx.health()),
        physics_(in.description, in.scenario, in.seed, static_cast<double>(dt_ns_) * 1e-9),
        motors_(LegConfig(opt, physics_, in.world_spec)),
        dds_(opt.dds),
        can_config_(CanConfig(opt, ctx.stack())),
        can_(can_config_),
        world_(SetUpWorld(in.world_spec, in.description, in.seed, static_cast<double>(dt_ns_) * 1e-9,
                          &physics_, &dds_, &can_)),
        truth_(ctx.stack()),
        summary_(opt.fall),
        evaluation_(ctx.stack(), EvalConfig(opt, in.duration_s, lockstep_)) {
    if (!opt.write_mjcf.empty()) std::ofstream(opt.write_mjcf) << physics_.scene().xml;
    // An unmodelled cart: its position goes into the evaluation (series.csv cart_x/y, summary cart_* keys).
    if (const int cart = mj_name2id(physics_.model(), mjOBJ_BODY, "cart"); cart >= 0)
      evaluation_.WatchCart(physics_.data()->xpos + 3 * cart);
    if (lockstep_) {
      master_ = std::make_unique<runtime::LockstepMaster>(
          ctx.stack(), 0, static_cast<int64_t>(opt.process.lockstep_evict_after_s * 1e9));
      driver_ = std::make_unique<LockstepProbe>(ctx.stack(), opt.go2_driver_name);
    }
    if (opt.record) StartRecorder();
    health_.DeclareCounter(kLowCmdAccepted, "lowcmd_accepted");
    health_.DeclareCounter(kLowCmdRejected, "lowcmd_rejected");
    health_.DeclareCounter(kLockstepCmdTimeouts, "lockstep_cmd_timeouts");
    health_.DeclareCounter(kDampingEvents, "damping_events");
    health_.DeclareCounter(kCanFramesReceived, "can_frames_rx");
    health_.DeclareCounter(kArmWatchdogTrips, "arm_watchdog_trips");
    health_.DeclareCounter(kLowStatePublished, "lowstate_published");
    health_.DeclareCounter(kEvictions, "lockstep_evictions");
    health_.SetState(ipc::ProcessState::kRunning);
    health_.PublishNow(lockstep_ ? 0 : runtime::MonotonicNowNs());
  }

  // Lockstep: waits for the participants and for the stack to be armed. false: it never was (exit 0).
  bool WaitForStart() {
    if (lockstep_ && opt_.process.lockstep_participants > 0 &&
        !master_->WaitForParticipants(opt_.process.lockstep_participants, 60'000'000'000LL)) {
      runtime::Log(ipc::LogLevel::kError, "only some of %d lockstep participants registered within 60 s",
                   opt_.process.lockstep_participants);
    }
    // Deterministic start: simulated time begins only once the supervisor has armed the stack (the drivers
    // pass commands only when ARMED), so every run of a scenario starts from the same instant. Heartbeats
    // keep going.
    if (lockstep_ && opt_.process.lockstep_start_when_armed) {
      auto idle = [&] {
        health_.Beat();
        health_.PublishNow(0);
      };
      if (!runtime::WaitForStackArmed(opt_.process.stack, 3600'000'000'000LL, idle)) return false;
    }
    if (lockstep_) runtime::WaitForParkedParticipants(*master_);
    if (!opt_.quiet)
      runtime::Log(ipc::LogLevel::kInfo,
                   "scenario %s (terrain %s, seed %" PRIu64
                   "), %s clock, dt %.3f ms, DDS domain %u on %s, CAN link %s",
                   in_.scenario.name.c_str(), ToString(in_.scenario.terrain), in_.seed,
                   lockstep_ ? "lockstep" : "wall", static_cast<double>(dt_ns_) * 1e-6, opt_.dds.domain_id,
                   opt_.dds.network_interface.c_str(), can_config_.link.c_str());
    return true;
  }

  void Run() {
    const int64_t end_ns =
        in_.duration_s > 0 ? static_cast<int64_t>(std::llround(in_.duration_s * 1e9)) : INT64_MAX;
    // `locomanip run` on the lockstep clock: hold time at the end of the run and wait for SIGTERM (the
    // supervisor stops the stack), so the run lasts exactly its duration however fast the simulation goes.
    const int64_t hold_ns = lockstep_ && opt_.process.lockstep_stop_at_s > 0
                                ? static_cast<int64_t>(std::llround(opt_.process.lockstep_stop_at_s * 1e9))
                                : INT64_MAX;
    PublishInitialState();
    wall_start_ = runtime::MonotonicNowNs();
    for (int64_t k = 0; !runtime::StopRequested().load(std::memory_order_relaxed) && t_ < end_ns; ++k) {
      t_ = k * dt_ns_;
      if (t_ >= end_ns) break;
      if (t_ > hold_ns) {  // AdvanceTo(hold) has run: every cycle due at the hold instant is done
        while (!runtime::StopRequested().load(std::memory_order_relaxed)) {
          health_.Beat();
          health_.PublishNow(t_);
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        break;
      }
      if (!Step(k)) break;
      t_ += dt_ns_;
    }
    if (master_) master_->Stop();
    health_.SetState(ipc::ProcessState::kStopping);
    health_.PublishNow(lockstep_ ? t_ : runtime::MonotonicNowNs());
    if (recorder_) recorder_->Finish();  // the last frame, the end of the video
  }

  void WriteSummary();

 private:
  void StartRecorder() {
    RenderConfig rc = opt_.render;
    rc.track_body = mj_name2id(physics_.model(), mjOBJ_BODY, in_.description.bodies.at(0).name.c_str());
    recorder_ = std::make_unique<Recorder>(physics_.model(), rc);
    render_backend_ = recorder_->WaitReady();
    if (render_backend_.empty()) {
      runtime::Log(ipc::LogLevel::kError, "rendering disabled: %s", recorder_->error().c_str());
      render_backend_ = "failed";
    } else if (!opt_.quiet) {
      runtime::Log(ipc::LogLevel::kInfo, "rendering with %s", render_backend_.c_str());
    }
  }

  // The state of instant 0, before the first step.
  void PublishInitialState() {
    // Lockstep start-up: once the driver is registered, wait until its DDS endpoints are matched both ways,
    // so that LowState(0) reaches it and its first LowCmd reaches us (volatile topics: a sample published
    // before matching is simply lost, and the driver's first cycle would wait for it in vain).
    if (lockstep_ && driver_->registered() &&
        !dds_.WaitForPeer(
            std::chrono::milliseconds(static_cast<int64_t>(opt_.lockstep_command_wait_s * 1e3) + 10'000)))
      runtime::Log(ipc::LogLevel::kWarn,
                   "lockstep: driver '%s' is registered but its DDS endpoints were not matched",
                   opt_.go2_driver_name.c_str());
    physics_.Prepare();  // sensors of x(0)
    dds_.StepSensors();  // world: this step's IMU noise (no-op in the ideal world)
    dds_.Publish(physics_, motors_, 0);
    truth_.Publish(physics_, push_total_, 0);
    summary_.Add(truth_.last());
    evaluation_.Step(truth_.last(), lockstep_ ? 0 : runtime::MonotonicNowNs());
  }

  // Physics step k, from t = k·dt to t + dt. false: the run ends (the clock master stopped, the viewer
  // closed).
  bool Step(int64_t k) {
    const int64_t t = t_;
    const int64_t exec_start = runtime::MonotonicNowNs();
    health_.Beat();
    if (lockstep_) {
      dds_.Drain(&motors_, t);  // anything that arrived between steps belongs to this instant
      const uint64_t cycles_before = driver_->Cycles();
      const uint64_t taken_before = dds_.taken();
      if (!master_->AdvanceTo(t)) return false;
      // The driver sends exactly one LowCmd per cycle; its frame may still be in flight through the loopback.
      const auto command_wait =
          std::chrono::nanoseconds(static_cast<int64_t>(opt_.lockstep_command_wait_s * 1e9));
      if (driver_->Cycles() > cycles_before && !dds_.WaitForCommands(taken_before, command_wait, &motors_, t))
        ++lockstep_timeouts_;
    }
    dds_.Drain(&motors_, t);
    can_.Step(t, &physics_);  // arm torques and finger targets from the actuator emulator
    for (int i = 0; i < kLegs; ++i) {
      q_[static_cast<std::size_t>(i)] = physics_.leg_q(i);
      dq_[static_cast<std::size_t>(i)] = physics_.leg_dq(i);
    }
    motors_.Compute(t, q_, dq_, &tau_);
    if (world_.actuators) world_.actuators->Apply(dq_, &tau_);  // lag and torque–speed envelope
    for (int i = 0; i < kLegs; ++i) physics_.SetLegTorque(i, tau_[static_cast<std::size_t>(i)]);
    ActivePushes(in_.scenario, t, &push_trunk_, &push_ee_);
    for (std::size_t i = 0; i < 3; ++i) push_total_[i] = push_trunk_[i] + push_ee_[i];
    physics_.SetPushes(push_trunk_, push_ee_);
    physics_.Advance();  // x(t + dt)
    // The foot sensors, from the contact forces of the step just taken (valid before Prepare).
    for (int f = 0; f < 4; ++f) foot_force_n_[static_cast<std::size_t>(f)] = physics_.FootNormalForce(f);
    dds_.SetFootForces(foot_force_n_);
    physics_.Prepare();  // its kinematics, contacts and sensors
    dds_.StepSensors();
    physics_.StepObjects();  // grasp, latches (objects.hpp): from the next step
    const int64_t t1 = t + dt_ns_;
    if ((k + 1) % opt_.lowstate_every == 0) dds_.Publish(physics_, motors_, t1);
    truth_.Publish(physics_, push_total_, t1);
    summary_.Add(truth_.last());
    // Freshness of the reference on the writers' clock: on the lockstep clock the instant t the participants
    // just ran at.
    evaluation_.Step(truth_.last(), lockstep_ ? t : runtime::MonotonicNowNs());
    if (recorder_) {
      recorder_->Offer(physics_.data(), t1, /*wait=*/lockstep_);
      if (recorder_->viewer_closed()) return false;
    }
    PublishHealth(k, exec_start);
    return true;
  }

  // The health counters and the step's timing; on the wall clock, the wait for the next step.
  void PublishHealth(int64_t k, int64_t exec_start) {
    const go2::WireCounters& wc = dds_.lowcmd_counters();
    health_.SetCounter(kLowCmdAccepted, wc.accepted);
    health_.SetCounter(kLowCmdRejected, wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
    health_.SetCounter(kLockstepCmdTimeouts, lockstep_timeouts_);
    health_.SetCounter(kDampingEvents, motors_.counters().timeout_events);
    health_.SetCounter(kCanFramesReceived, can_.counters().frames_received);
    health_.SetCounter(kArmWatchdogTrips, can_.emulator().counters().watchdog_trips);
    health_.SetCounter(kLowStatePublished, dds_.lowstate_written());
    health_.SetCounter(kEvictions, master_ ? master_->evictions() : 0);
    exec_.Add(static_cast<float>(runtime::MonotonicNowNs() - exec_start) * 1e-3f);
    const int64_t t1 = t_ + dt_ns_;
    if (lockstep_) {
      health_.MaybePublish(t1, exec_, late_, static_cast<uint64_t>(k + 1), 0, 0);
      return;
    }
    // Real time: the next step is due at wall_start + (k + 1)·dt. A step that finds itself more than 100 ms
    // behind (a stall, rendering in the viewer) re-anchors the schedule instead of running fast to catch up.
    const int64_t due = wall_start_ + t1;
    const int64_t now = runtime::MonotonicNowNs();
    late_.Add(static_cast<float>(std::max<int64_t>(0, now - due)) * 1e-3f);
    if (now > due) ++wall_overruns_;
    if (now - due > 100'000'000) {
      wall_start_ = now - t1;
      ++wall_resyncs_;
    }
    health_.MaybePublish(now, exec_, late_, static_cast<uint64_t>(k + 1), wall_resyncs_, wall_overruns_);
    runtime::WallClock().WaitUntil(wall_start_ + t1);
  }

  // The summary's keys beside RunSummary's own: the run, the wire counters, the world, the evaluation.
  std::vector<SummaryField> SummaryFields(const std::string& series_path);

  const SimOptions& opt_;
  const SimInputs& in_;
  const bool lockstep_;
  const int64_t dt_ns_;
  runtime::HealthPublisher& health_;
  Physics physics_;
  LegMotors motors_;
  DdsBridge dds_;
  const CanBridgeConfig can_config_;
  CanBridge can_;
  WorldModels world_;
  TruthPublisher truth_;
  RunSummary summary_;
  RunEvaluation evaluation_;
  std::unique_ptr<runtime::LockstepMaster> master_;
  std::unique_ptr<LockstepProbe> driver_;
  std::unique_ptr<Recorder> recorder_;
  std::string render_backend_ = "none";
  // The loop's state.
  int64_t t_ = 0, wall_start_ = 0;
  uint64_t lockstep_timeouts_ = 0, wall_overruns_ = 0, wall_resyncs_ = 0;
  runtime::CycleStats exec_, late_;
  std::array<double, 12> q_{}, dq_{}, tau_{};
  std::array<double, 3> push_trunk_{}, push_ee_{}, push_total_{};
  std::array<double, 4> foot_force_n_{};
};

std::vector<SummaryField> Simulation::SummaryFields(const std::string& series_path) {
  using record::Json;
  const go2::WireCounters& wc = dds_.lowcmd_counters();
  const auto& em = can_.emulator().counters();
  char hash[24];
  std::snprintf(hash, sizeof(hash), "%016" PRIx64, physics_.StateHash());
  std::vector<SummaryField> extra = {
      {"scenario", Json(in_.scenario.name)},
      {"terrain", Json(ToString(in_.scenario.terrain))},
      {"seed", Json(in_.seed)},
      {"clock", Json(lockstep_ ? "lockstep" : "wall")},
      {"dt_s", Json(static_cast<double>(dt_ns_) * 1e-9)},
      {"steps", Json(static_cast<uint64_t>(physics_.steps()))},
      {"blocks", Json(physics_.scene().blocks.size())},
      {"lowcmd_received", Json(wc.taken)},
      {"lowcmd_accepted", Json(wc.accepted)},
      {"lowcmd_bad_crc", Json(wc.bad_crc)},
      {"lowcmd_bad_head", Json(wc.bad_head)},
      {"lowcmd_bad_level_flag", Json(wc.bad_level_flag)},
      {"lowcmd_non_finite", Json(wc.non_finite)},
      {"lowcmd_writers_seen", Json(wc.writers_seen)},
      {"lowcmd_samples_from_other_writers", Json(wc.from_other_writers)},
      {"lowstate_published", Json(dds_.lowstate_written())},
      {"lowstate_write_errors", Json(dds_.lowstate_write_errors())},
      {"command_timeouts_to_damping", Json(motors_.counters().timeout_events)},
      {"damping_steps", Json(motors_.counters().damping_steps)},
      {"lockstep_cmd_timeouts", Json(lockstep_timeouts_)},
      {"lockstep_evictions", Json(master_ ? master_->evictions() : 0)},
      {"wall_overruns", Json(wall_overruns_)},
      {"wall_resyncs", Json(wall_resyncs_)},
      {"can_frames_received", Json(can_.counters().frames_received)},
      {"can_frames_sent", Json(can_.counters().frames_sent)},
      {"can_send_failures", Json(can_.counters().send_failures)},
      {"can_frames_rejected", Json(em.frames_rejected)},
      {"arm_commands_received", Json(em.commands_received)},
      {"arm_mode_switches", Json(em.mode_switch_accepted)},
      {"arm_watchdog_trips", Json(em.watchdog_trips)},
      {"arm_faults", Json(em.faults_raised)},
      {"render_backend", Json(render_backend_)},
      {"video_frames", Json(recorder_ ? recorder_->frames_written() : 0)},
      {"video_frames_dropped", Json(recorder_ ? recorder_->frames_dropped() : 0)},
      {"final_state_hash", Json(hash)},
      {"initial_perturbation", Json(opt_.initial_perturbation)},  // dx, dy (m), roll, pitch, yaw (rad)
  };
  world::WorldOutcome outcome;
  outcome.frictions = world_.frictions ? &*world_.frictions : nullptr;
  outcome.scenario_friction = in_.scenario.friction;
  for (int j = 0; j < kArm; ++j) outcome.arm_armature[static_cast<std::size_t>(j)] = physics_.arm_armature(j);
  outcome.lowstate_link = dds_.link_counters();
  outcome.arm_link = can_.link_counters();
  outcome.leg_command_delay_overflows = motors_.counters().delay_overflows;
  extra.emplace_back("world", world::WorldJson(in_.world_spec, outcome));
  for (auto& field : evaluation_.SummaryFields()) extra.push_back(std::move(field));
  if (physics_.objects())
    for (auto& field : physics_.objects()->SummaryFields(physics_.data())) extra.push_back(std::move(field));
  extra.emplace_back("series_csv", series_path.empty() ? Json(nullptr) : Json(series_path));
  return extra;
}

// series.csv and sim_summary.json (explicit paths, else in --out), and the closing log line.
void Simulation::WriteSummary() {
  std::string series_path = opt_.series_csv;
  if (series_path.empty() && !opt_.out_dir.empty()) {
    std::filesystem::create_directories(opt_.out_dir);
    series_path = opt_.out_dir + "/series.csv";
  }
  if (!series_path.empty()) {
    std::string error;
    if (!evaluation_.WriteSeriesCsv(series_path, &error)) {
      runtime::Log(ipc::LogLevel::kError, "series: %s", error.c_str());
      series_path.clear();
    }
  }
  const std::string json = summary_.ToJson(SummaryFields(series_path));
  std::string path = opt_.summary_json;
  if (path.empty() && !opt_.out_dir.empty()) {
    std::filesystem::create_directories(opt_.out_dir);
    path = opt_.out_dir + "/sim_summary.json";
  }
  if (!path.empty()) {
    std::ofstream out(path);
    out << json;
    if (!out.flush()) runtime::Log(ipc::LogLevel::kError, "cannot write the summary to %s", path.c_str());
  }
  const go2::WireCounters& wc = dds_.lowcmd_counters();
  if (!opt_.quiet)
    runtime::Log(ipc::LogLevel::kInfo,
                 "stopped at t = %.3f s: distance %.3f m, fell %s, LowCmd accepted %" PRIu64
                 " / received %" PRIu64 ", lockstep timeouts %" PRIu64,
                 static_cast<double>(t_) * 1e-9, summary_.distance_m(), summary_.fell() ? "yes" : "no",
                 wc.accepted, wc.taken, lockstep_timeouts_);
}

}  // namespace

int RunSimulator(const SimOptions& opt) {
  SimInputs in;
  if (!LoadInputs(opt, &in)) return 2;
  try {
    runtime::ProcessContext ctx(opt.process, /*participate_in_lockstep=*/false);
    Simulation sim(opt, in, ctx);
    if (!sim.WaitForStart()) return 0;
    sim.Run();
    sim.WriteSummary();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace locomanip::sim

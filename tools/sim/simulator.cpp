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

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}
std::string U(uint64_t v) { return std::to_string(v); }
std::string JsonArray(const std::array<double, 5>& v) {
  std::string out = "[";
  char buf[32];
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "%s%.17g", i ? "," : "", v[i]);
    out += buf;
  }
  return out + "]";
}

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

}  // namespace

int RunSimulator(const SimOptions& opt) {
  // --- configuration (errors → exit 2) ------------------------------------------------------------------------
  Scenario scenario;
  model::RobotDescription description;
  config::WorldSpec world_spec;  // built-in: the ideal world
  try {
    if (!opt.world_path.empty()) world_spec = config::LoadWorld(opt.world_path);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip-sim: world error: %s\n", e.what());
    return 2;
  }
  try {
    if (!opt.scenario_path.empty()) scenario = LoadScenario(opt.scenario_path);
    ApplyInitialPerturbation(opt.initial_perturbation, &scenario.initial);
    description = model::LoadRobotDescription(opt.robot_path.empty() ? model::DefaultRobotDescriptionPath()
                                                                       : opt.robot_path);
    // The robot as built, as the controllers load it (model::SetArmArmature): the MJCF is generated with it.
    if (world_spec.actuators.arm.armature) model::SetArmArmature(description, *world_spec.actuators.arm.armature);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "locomanip-sim: scenario error: %s\n", e.what());
    return 2;
  } catch (const model::DescriptionError& e) {
    std::fprintf(stderr, "locomanip-sim: robot description error: %s\n", e.what());
    return 2;
  }
  if (opt.process.rate_hz < 1000.0) {
    std::fprintf(stderr, "locomanip-sim: --rate %g Hz: the physics rate must be at least 1000 Hz\n",
                 opt.process.rate_hz);
    return 2;
  }
  if (opt.lowstate_every < 1) {
    std::fprintf(stderr, "locomanip-sim: --lowstate-every must be >= 1\n");
    return 2;
  }
  const uint64_t seed = opt.seed ? *opt.seed : scenario.seed.value_or(0);
  // --duration wins over the scenario's duration_s; 0 (either) = until SIGTERM.
  const double duration_s = opt.duration_s ? *opt.duration_s : scenario.duration_s.value_or(0.0);

  try {
    runtime::ProcessContext ctx(opt.process, /*participate_in_lockstep=*/false);
    const bool lockstep = ctx.lockstep();
    const int64_t dt_ns = ctx.period_ns();
    auto& health = ctx.health();

    // --- the world and the bridges ----------------------------------------------------------------------------
    Physics physics(description, scenario, seed, static_cast<double>(dt_ns) * 1e-9);
    if (!opt.write_mjcf.empty()) std::ofstream(opt.write_mjcf) << physics.scene().xml;
    LegMotorConfig leg_config;
    leg_config.timeout_ns = opt.command_timeout_ns;
    leg_config.damping_kd = opt.damping_kd;
    for (int i = 0; i < kLegs; ++i) leg_config.torque_limit[static_cast<std::size_t>(i)] = physics.leg_torque_limit(i);
    leg_config.command_delay_ns = std::llround(world_spec.actuators.go2.command_delay_ms * 1e6);
    LegMotors motors(leg_config);
    DdsBridge dds(opt.dds);
    CanBridgeConfig can_config;
    can_config.link = opt.can_link.empty() ? "arm-" + ctx.stack() : opt.can_link;
    can_config.dir = opt.can_dir;
    CanBridge can(can_config);
    WorldModels world =
        SetUpWorld(world_spec, description, seed, static_cast<double>(dt_ns) * 1e-9, &physics, &dds, &can);
    std::array<double, 4> foot_force_n{};
    TruthPublisher truth(ctx.stack());
    RunSummary summary(opt.fall);
    // Commanded vs achieved motion and the planner's solves (evaluation.hpp): storage reserved here for the run's
    // length (the duration, else the lockstep stop time, else default_capacity_s).
    EvaluationConfig eval_config;
    eval_config.reference_timeout_ns = static_cast<int64_t>(std::llround(opt.reference_timeout_s * 1e9));
    eval_config.expected_duration_s =
        duration_s > 0 ? duration_s : (lockstep ? opt.process.lockstep_stop_at_s : 0.0);
    if (eval_config.expected_duration_s > 0) eval_config.expected_duration_s += 1.0;
    RunEvaluation evaluation(ctx.stack(), eval_config);
    // An unmodelled cart: its position goes into the evaluation (series.csv cart_x/y, summary cart_* keys).
    if (const int cart = mj_name2id(physics.model(), mjOBJ_BODY, "cart"); cart >= 0)
      evaluation.WatchCart(physics.data()->xpos + 3 * cart);
    std::unique_ptr<runtime::LockstepMaster> master;
    std::unique_ptr<LockstepProbe> driver;
    if (lockstep) {
      master = std::make_unique<runtime::LockstepMaster>(ctx.stack(), 0,
                                                         static_cast<int64_t>(opt.process.lockstep_evict_after_s * 1e9));
      driver = std::make_unique<LockstepProbe>(ctx.stack(), opt.go2_driver_name);
    }
    std::unique_ptr<Recorder> recorder;
    std::string render_backend = "none";
    if (opt.record) {
      RenderConfig rc = opt.render;
      rc.track_body = mj_name2id(physics.model(), mjOBJ_BODY, description.bodies.at(0).name.c_str());
      recorder = std::make_unique<Recorder>(physics.model(), rc);
      render_backend = recorder->WaitReady();
      if (render_backend.empty()) {
        runtime::Log(ipc::LogLevel::kError, "rendering disabled: %s", recorder->error().c_str());
        render_backend = "failed";
      } else if (!opt.quiet) {
        runtime::Log(ipc::LogLevel::kInfo, "rendering with %s", render_backend.c_str());
      }
    }

    health.DeclareCounter(kLowCmdAccepted, "lowcmd_accepted");
    health.DeclareCounter(kLowCmdRejected, "lowcmd_rejected");
    health.DeclareCounter(kLockstepCmdTimeouts, "lockstep_cmd_timeouts");
    health.DeclareCounter(kDampingEvents, "damping_events");
    health.DeclareCounter(kCanFramesReceived, "can_frames_rx");
    health.DeclareCounter(kArmWatchdogTrips, "arm_watchdog_trips");
    health.DeclareCounter(kLowStatePublished, "lowstate_published");
    health.DeclareCounter(kEvictions, "lockstep_evictions");
    health.SetState(ipc::ProcessState::kRunning);
    health.PublishNow(lockstep ? 0 : runtime::MonotonicNowNs());

    if (lockstep && opt.process.lockstep_participants > 0 &&
        !master->WaitForParticipants(opt.process.lockstep_participants, 60'000'000'000LL)) {
      runtime::Log(ipc::LogLevel::kError, "only some of %d lockstep participants registered within 60 s",
                   opt.process.lockstep_participants);
    }
    // Deterministic start: simulated time begins only once the supervisor has armed the stack (the drivers pass
    // commands only when ARMED), so every run of a scenario starts from the same instant. Heartbeats keep going.
    if (lockstep && opt.process.lockstep_start_when_armed) {
      auto idle = [&] {
        health.Beat();
        health.PublishNow(0);
      };
      if (!runtime::WaitForStackArmed(opt.process.stack, 3600'000'000'000LL, idle)) return 0;
    }
    if (!opt.quiet)
      runtime::Log(ipc::LogLevel::kInfo,
                   "scenario %s (terrain %s, seed %" PRIu64 "), %s clock, dt %.3f ms, DDS domain %u on %s, CAN link %s",
                   scenario.name.c_str(), ToString(scenario.terrain), seed, lockstep ? "lockstep" : "wall",
                   static_cast<double>(dt_ns) * 1e-6, opt.dds.domain_id, opt.dds.network_interface.c_str(),
                   can_config.link.c_str());

    // --- the loop (see simulator.hpp for the step) -----------------------------------------------------------
    const int64_t end_ns = duration_s > 0 ? static_cast<int64_t>(std::llround(duration_s * 1e9)) : INT64_MAX;
    // `locomanip run` on the lockstep clock: hold time at the end of the run and wait for SIGTERM (the supervisor
    // stops the stack), so the run lasts exactly its duration however fast the simulation goes.
    const int64_t hold_ns = lockstep && opt.process.lockstep_stop_at_s > 0
                                ? static_cast<int64_t>(std::llround(opt.process.lockstep_stop_at_s * 1e9))
                                : INT64_MAX;
    const auto command_wait = std::chrono::nanoseconds(static_cast<int64_t>(opt.lockstep_command_wait_s * 1e9));
    uint64_t lockstep_timeouts = 0, wall_overruns = 0, wall_resyncs = 0;
    runtime::CycleStats exec, late;
    std::array<double, 12> q{}, dq{}, tau{};
    std::array<double, 3> push_trunk{}, push_ee{}, push_total{};

    // Lockstep start-up: once the driver is registered, wait until its DDS endpoints are matched both ways, so that
    // LowState(0) reaches it and its first LowCmd reaches us (volatile topics: a sample published before matching
    // is simply lost, and the driver's first cycle would wait for it in vain).
    if (lockstep && driver->registered() &&
        !dds.WaitForPeer(std::chrono::milliseconds(static_cast<int64_t>(opt.lockstep_command_wait_s * 1e3) + 10'000)))
      runtime::Log(ipc::LogLevel::kWarn, "lockstep: driver '%s' is registered but its DDS endpoints were not matched",
                   opt.go2_driver_name.c_str());
    physics.Prepare();  // sensors of x(0)
    dds.StepSensors();  // world: this step's IMU noise (no-op in the ideal world)
    dds.Publish(physics, motors, 0);
    truth.Publish(physics, push_total, 0);
    summary.Add(truth.last());
    evaluation.Step(truth.last(), lockstep ? 0 : runtime::MonotonicNowNs());
    int64_t wall_start = runtime::MonotonicNowNs();
    int64_t t = 0;
    for (int64_t k = 0; !runtime::StopRequested().load(std::memory_order_relaxed) && t < end_ns; ++k) {
      t = k * dt_ns;
      if (t >= end_ns) break;
      if (t > hold_ns) {  // AdvanceTo(hold) has run: every cycle due at the hold instant is done
        while (!runtime::StopRequested().load(std::memory_order_relaxed)) {
          health.Beat();
          health.PublishNow(t);
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        break;
      }
      const int64_t exec_start = runtime::MonotonicNowNs();
      health.Beat();
      if (lockstep) {
        dds.Drain(&motors, t);  // anything that arrived between steps belongs to this instant
        const uint64_t cycles_before = driver->Cycles();
        const uint64_t taken_before = dds.taken();
        if (!master->AdvanceTo(t)) break;
        // The driver sends exactly one LowCmd per cycle; its frame may still be in flight through the loopback.
        if (driver->Cycles() > cycles_before && !dds.WaitForCommands(taken_before, command_wait, &motors, t))
          ++lockstep_timeouts;
      }
      dds.Drain(&motors, t);
      can.Step(t, &physics);  // arm torques and finger targets from the actuator emulator
      for (int i = 0; i < kLegs; ++i) {
        q[static_cast<std::size_t>(i)] = physics.leg_q(i);
        dq[static_cast<std::size_t>(i)] = physics.leg_dq(i);
      }
      motors.Compute(t, q, dq, &tau);
      if (world.actuators) world.actuators->Apply(dq, &tau);  // lag and torque–speed envelope
      for (int i = 0; i < kLegs; ++i) physics.SetLegTorque(i, tau[static_cast<std::size_t>(i)]);
      ActivePushes(scenario, t, &push_trunk, &push_ee);
      for (std::size_t i = 0; i < 3; ++i) push_total[i] = push_trunk[i] + push_ee[i];
      physics.SetPushes(push_trunk, push_ee);
      physics.Advance();   // x(t + dt)
      // The foot sensors, from the contact forces of the step just taken (valid before Prepare).
      for (int f = 0; f < 4; ++f) foot_force_n[static_cast<std::size_t>(f)] = physics.FootNormalForce(f);
      dds.SetFootForces(foot_force_n);
      physics.Prepare();   // its kinematics, contacts and sensors
      dds.StepSensors();
      physics.StepObjects();  // grasp, latches (objects.hpp): from the next step
      const int64_t t1 = t + dt_ns;
      if ((k + 1) % opt.lowstate_every == 0) dds.Publish(physics, motors, t1);
      truth.Publish(physics, push_total, t1);
      summary.Add(truth.last());
      // Freshness of the reference on the writers' clock: on the lockstep clock the instant t the participants
      // just ran at.
      evaluation.Step(truth.last(), lockstep ? t : runtime::MonotonicNowNs());
      if (recorder) {
        recorder->Offer(physics.data(), t1, /*wait=*/lockstep);
        if (recorder->viewer_closed()) break;
      }

      const go2::WireCounters& wc = dds.lowcmd_counters();
      health.SetCounter(kLowCmdAccepted, wc.accepted);
      health.SetCounter(kLowCmdRejected, wc.bad_crc + wc.bad_head + wc.bad_level_flag + wc.non_finite);
      health.SetCounter(kLockstepCmdTimeouts, lockstep_timeouts);
      health.SetCounter(kDampingEvents, motors.counters().timeout_events);
      health.SetCounter(kCanFramesReceived, can.counters().frames_received);
      health.SetCounter(kArmWatchdogTrips, can.emulator().counters().watchdog_trips);
      health.SetCounter(kLowStatePublished, dds.lowstate_written());
      health.SetCounter(kEvictions, master ? master->evictions() : 0);
      exec.Add(static_cast<float>(runtime::MonotonicNowNs() - exec_start) * 1e-3f);
      if (lockstep) {
        health.MaybePublish(t1, exec, late, static_cast<uint64_t>(k + 1), 0, 0);
      } else {
        // Real time: the next step is due at wall_start + (k + 1)·dt. A step that finds itself more than 100 ms
        // behind (a stall, rendering in the viewer) re-anchors the schedule instead of running fast to catch up.
        const int64_t due = wall_start + t1;
        const int64_t now = runtime::MonotonicNowNs();
        late.Add(static_cast<float>(std::max<int64_t>(0, now - due)) * 1e-3f);
        if (now > due) ++wall_overruns;
        if (now - due > 100'000'000) {
          wall_start = now - t1;
          ++wall_resyncs;
        }
        health.MaybePublish(now, exec, late, static_cast<uint64_t>(k + 1), wall_resyncs, wall_overruns);
        runtime::WallClock().WaitUntil(wall_start + t1);
      }
      t = t1;
    }
    if (master) master->Stop();
    health.SetState(ipc::ProcessState::kStopping);
    health.PublishNow(lockstep ? t : runtime::MonotonicNowNs());
    if (recorder) recorder->Finish();  // the last frame, the end of the video
    const uint64_t frames = recorder ? recorder->frames_written() : 0;
    const uint64_t dropped = recorder ? recorder->frames_dropped() : 0;

    // --- summary ------------------------------------------------------------------------------------------------
    const go2::WireCounters& wc = dds.lowcmd_counters();
    const auto& em = can.emulator().counters();
    char hash[24];
    std::snprintf(hash, sizeof(hash), "%016" PRIx64, physics.StateHash());
    std::string series_path = opt.series_csv;
    if (series_path.empty() && !opt.out_dir.empty()) {
      std::filesystem::create_directories(opt.out_dir);
      series_path = opt.out_dir + "/series.csv";
    }
    if (!series_path.empty()) {
      std::string error;
      if (!evaluation.WriteSeriesCsv(series_path, &error)) {
        runtime::Log(ipc::LogLevel::kError, "series: %s", error.c_str());
        series_path.clear();
      }
    }
    std::vector<std::pair<std::string, std::string>> extra = {
        {"scenario", Quote(scenario.name)},
        {"terrain", Quote(ToString(scenario.terrain))},
        {"seed", U(seed)},
        {"clock", Quote(lockstep ? "lockstep" : "wall")},
        {"dt_s", std::to_string(static_cast<double>(dt_ns) * 1e-9)},
        {"steps", U(static_cast<uint64_t>(physics.steps()))},
        {"blocks", U(physics.scene().blocks.size())},
        {"lowcmd_received", U(wc.taken)},
        {"lowcmd_accepted", U(wc.accepted)},
        {"lowcmd_bad_crc", U(wc.bad_crc)},
        {"lowcmd_bad_head", U(wc.bad_head)},
        {"lowcmd_bad_level_flag", U(wc.bad_level_flag)},
        {"lowcmd_non_finite", U(wc.non_finite)},
        {"lowcmd_writers_seen", U(wc.writers_seen)},
        {"lowcmd_samples_from_other_writers", U(wc.from_other_writers)},
        {"lowstate_published", U(dds.lowstate_written())},
        {"lowstate_write_errors", U(dds.lowstate_write_errors())},
        {"command_timeouts_to_damping", U(motors.counters().timeout_events)},
        {"damping_steps", U(motors.counters().damping_steps)},
        {"lockstep_cmd_timeouts", U(lockstep_timeouts)},
        {"lockstep_evictions", U(master ? master->evictions() : 0)},
        {"wall_overruns", U(wall_overruns)},
        {"wall_resyncs", U(wall_resyncs)},
        {"can_frames_received", U(can.counters().frames_received)},
        {"can_frames_sent", U(can.counters().frames_sent)},
        {"can_send_failures", U(can.counters().send_failures)},
        {"can_frames_rejected", U(em.frames_rejected)},
        {"arm_commands_received", U(em.commands_received)},
        {"arm_mode_switches", U(em.mode_switch_accepted)},
        {"arm_watchdog_trips", U(em.watchdog_trips)},
        {"arm_faults", U(em.faults_raised)},
        {"render_backend", Quote(render_backend)},
        {"video_frames", U(frames)},
        {"video_frames_dropped", U(dropped)},
        {"final_state_hash", Quote(hash)},
        {"initial_perturbation", JsonArray(opt.initial_perturbation)},  // dx, dy (m), roll, pitch, yaw (rad)
    };
    world::WorldOutcome outcome;
    outcome.frictions = world.frictions ? &*world.frictions : nullptr;
    outcome.scenario_friction = scenario.friction;
    for (int j = 0; j < kArm; ++j)
      outcome.arm_armature[static_cast<std::size_t>(j)] = physics.arm_armature(j);
    outcome.lowstate_link = dds.link_counters();
    outcome.arm_link = can.link_counters();
    outcome.leg_command_delay_overflows = motors.counters().delay_overflows;
    extra.emplace_back("world", world::WorldJson(world_spec, outcome));
    for (auto& field : evaluation.SummaryFields()) extra.push_back(std::move(field));
    if (physics.objects())
      for (auto& field : physics.objects()->SummaryFields(physics.data())) extra.push_back(std::move(field));
    extra.emplace_back("series_csv", series_path.empty() ? "null" : Quote(series_path));
    const std::string json = summary.ToJson(extra);
    std::string path = opt.summary_json;
    if (path.empty() && !opt.out_dir.empty()) {
      std::filesystem::create_directories(opt.out_dir);
      path = opt.out_dir + "/sim_summary.json";
    }
    if (!path.empty()) {
      std::ofstream out(path);
      out << json;
      if (!out.flush()) runtime::Log(ipc::LogLevel::kError, "cannot write the summary to %s", path.c_str());
    }
    if (!opt.quiet)
      runtime::Log(ipc::LogLevel::kInfo,
                   "stopped at t = %.3f s: distance %.3f m, fell %s, LowCmd accepted %" PRIu64 " / received %" PRIu64
                   ", lockstep timeouts %" PRIu64,
                   static_cast<double>(t) * 1e-9, summary.distance_m(), summary.fell() ? "yes" : "no", wc.accepted,
                   wc.taken, lockstep_timeouts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-sim: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace locomanip::sim

// locomanip-clock: owns the lockstep clock when no simulator does (tests, replay, controller-only runs). Waits for
// the expected participants, then advances simulated time in steps of 1/rate, as fast as the participants allow or
// paced at --rate-factor × real time.
#include <CLI/CLI.hpp>

#include <thread>

#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/periodic_loop.hpp"
#include "daemon/runtime/process_context.hpp"
#include "daemon/runtime/stack_start.hpp"

int main(int argc, char** argv) {
  using namespace locomanip;
  CLI::App app{"locomanip clock: lockstep clock master"};
  runtime::ProcessOptions options;
  runtime::AddProcessOptions(app, options, "clock", 1000);
  double rate_factor = 0;
  double duration_s = 0;
  app.add_option("--rate-factor", rate_factor, "pace simulated time at this multiple of real time (0: unpaced)");
  app.add_option("--duration", duration_s, "stop after this many simulated seconds (0: until SIGTERM)");
  CLI11_PARSE(app, argc, argv);
  options.clock = "lockstep";
  try {
    runtime::ProcessContext ctx(options, /*participate_in_lockstep=*/false);
    runtime::LockstepMaster master(ctx.stack(), 0, static_cast<int64_t>(options.lockstep_evict_after_s * 1e9));
    auto& health = ctx.health();
    health.DeclareCounter(0, "evictions");
    ctx.Ready();
    // While time stands still before the start, keep the heartbeat moving so the supervisor sees us alive.
    auto idle = [&] {
      health.Beat();
      health.PublishNow(0);
    };
    if (options.lockstep_participants > 0 &&
        !master.WaitForParticipants(options.lockstep_participants, 60'000'000'000LL)) {
      runtime::Log(ipc::LogLevel::kError, "only some of %d lockstep participants registered within 60 s",
                   options.lockstep_participants);
    }
    if (options.lockstep_start_when_armed && !runtime::WaitForStackArmed(ctx.stack(), 3600'000'000'000LL, idle)) {
      return runtime::StopRequested().load() ? 0 : 1;
    }
    runtime::WaitForParkedParticipants(master);
    // From here on the health record is stamped in simulated time. Ready() stamped it on the wall clock, and when
    // the stack was armed before this point no idle() call replaced that stamp: MaybePublish would then have
    // waited for simulated time to catch up with the wall clock (hours) and the record showed rate 0.
    health.PublishNow(0);
    runtime::CycleStats exec, late;
    const int64_t dt = ctx.period_ns();
    const int64_t wall_start = runtime::MonotonicNowNs();
    uint64_t steps = 0;
    for (int64_t t = 0; !runtime::StopRequested().load(); t += dt) {
      const int64_t t0 = runtime::MonotonicNowNs();
      health.Beat();
      if (!master.AdvanceTo(t)) break;
      ++steps;
      exec.Add(static_cast<float>(runtime::MonotonicNowNs() - t0) * 1e-3f);
      health.SetCounter(0, master.evictions());
      health.MaybePublish(t, exec, late, steps, 0, 0);
      if (duration_s > 0 && t >= static_cast<int64_t>(duration_s * 1e9)) break;
      if (options.lockstep_stop_at_s > 0 && t >= static_cast<int64_t>(options.lockstep_stop_at_s * 1e9)) {
        // End of a bounded run: time stands still, the process stays (the supervisor stops the stack).
        while (!runtime::StopRequested().load()) {
          idle();
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
        break;
      }
      if (rate_factor > 0) {
        const int64_t due = wall_start + static_cast<int64_t>(static_cast<double>(t + dt) / rate_factor);
        runtime::WallClock().WaitUntil(due);
      }
    }
    master.Stop();
    health.SetState(ipc::ProcessState::kStopping);
    health.PublishNow(master.Now());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "locomanip-clock: %s\n", e.what());
    return 1;
  }
  return 0;
}

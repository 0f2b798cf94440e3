#include "tools/replay/replayer.hpp"

#include <fcntl.h>
#include <fnmatch.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "config/loader/config_node.hpp"
#include "daemon/runtime/clock.hpp"
#include "daemon/runtime/lockstep_clock.hpp"
#include "daemon/runtime/signals.hpp"
#include "daemon/supervisor/deployment_config.hpp"
#include "daemon/supervisor/process_manager.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/segment.hpp"
#include "record/channel_tap.hpp"

namespace locomanip::replay {
namespace {

// A raw publisher of one recorded channel, whatever its type (the types of ipc/messages/).
class Injector {
 public:
  virtual ~Injector() = default;
  virtual void Publish(const std::string& bytes) = 0;
};

template <class T>
class TypedInjector final : public Injector {
 public:
  TypedInjector(const std::string& stack, const std::string& channel) : writer_(stack, channel) {}
  void Publish(const std::string& bytes) override {
    T m;
    std::memcpy(&m, bytes.data(), sizeof(T));
    writer_.PublishRaw(m);
  }

 private:
  ipc::LatestWriter<T> writer_;
};

template <class T>
bool TryMake(const record::MessageLayout& l, const std::string& stack, const std::string& channel,
             std::unique_ptr<Injector>* out) {
  if (std::strcmp(l.type_name, T::kTypeName) != 0) return false;
  if (l.layout_hash != ipc::LayoutHash<T>())
    throw ReplayError("channel " + channel + ": the field table of " + l.type_name + " and ipc disagree");
  *out = std::make_unique<TypedInjector<T>>(stack, channel);
  return true;
}

std::unique_ptr<Injector> MakeInjector(const record::MessageLayout& l, const std::string& stack,
                                       const std::string& channel) {
  std::unique_ptr<Injector> out;
  TryMake<ipc::Go2State>(l, stack, channel, &out) || TryMake<ipc::Go2Command>(l, stack, channel, &out) ||
      TryMake<ipc::ArmState>(l, stack, channel, &out) || TryMake<ipc::ArmCommand>(l, stack, channel, &out) ||
      TryMake<ipc::SimTruth>(l, stack, channel, &out) || TryMake<ipc::BaseEstimate>(l, stack, channel, &out) ||
      TryMake<ipc::NmpcPlan>(l, stack, channel, &out) || TryMake<ipc::Reference>(l, stack, channel, &out);
  if (!out) throw ReplayError("channel " + channel + ": type " + l.type_name + " cannot be injected by this build");
  return out;
}

bool Matches(const std::vector<std::string>& globs, const std::string& name) {
  if (globs.empty()) return true;
  for (const auto& g : globs)
    if (::fnmatch(g.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

bool SystemChannel(const std::string& c) {
  return c.rfind("health.", 0) == 0 || c.rfind("log.", 0) == 0 || c.rfind("supervisor.", 0) == 0 || c == "clock";
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

daemon::DeploymentConfig LoadDeployment(const ReplayOptions& o, const Recording& rec) {
  daemon::VariableOverrides vars = rec.variables();
  vars.erase("config_dir");
  vars.erase("record");  // never record the replay through the deployment's own variable
  for (const auto& [k, v] : o.variables) vars[k] = v;
  try {
    if (!o.config_path.empty()) {
      // Another deployment file: only the variables it declares carry over.
      const auto probe = daemon::LoadDeploymentConfig(o.config_path);
      for (auto it = vars.begin(); it != vars.end();)
        it = probe.variables.count(it->first) || o.variables.count(it->first) ? std::next(it) : vars.erase(it);
      return daemon::LoadDeploymentConfig(o.config_path, vars);
    }
    if (rec.config_content.empty())
      throw ReplayError("the recording stores no deployment file (recorded outside `locomanip run --record`?): "
                        "pass --config FILE");
    return daemon::ParseDeploymentConfig(rec.config_content, rec.config_path, vars);
  } catch (const config::ConfigError& e) {
    throw ReplayError(std::string("deployment: ") + e.what());
  }
}

// The replay's supervisor.status: the replayer plays the supervisor, so it publishes the status as one does,
// with a wall-clock stamp, from a thread every 10 ms, and at once on a mode change. The controllers judge it
// by its age on the wall clock (drivers::SupervisorGate); a heartbeat of its own keeps that age a few ms
// however long one step of the clock takes (an Ipopt solve inside a step can take longer than the gate's
// bound). The old way, a stamp ten years ahead, is refused by every reader since (ipc::Freshness::kAhead).
class StatusHeartbeat {
 public:
  StatusHeartbeat(const std::string& stack, ipc::SafetyMode mode, uint32_t num_processes,
                  const std::string& config)
      : writer_(stack, "supervisor.status") {
    status_.mode = mode;
    status_.num_processes = num_processes;
    ipc::CopyText(status_.reason, "replay");
    ipc::CopyText(status_.stack, stack.c_str());
    ipc::CopyText(status_.config_path, config.c_str());
    PublishLocked();
    thread_ = std::thread([this] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!stop_) {
        wake_.wait_for(lock, std::chrono::milliseconds(10));
        if (!stop_) PublishLocked();
      }
    });
  }
  ~StatusHeartbeat() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  StatusHeartbeat(const StatusHeartbeat&) = delete;
  StatusHeartbeat& operator=(const StatusHeartbeat&) = delete;

  // Publishes the new mode before returning, so that the next step of the clock sees it.
  void SetMode(ipc::SafetyMode mode) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (mode == status_.mode) return;
    status_.mode = mode;
    ++status_.mode_changes;
    status_.mode_since_ns = runtime::MonotonicNowNs();
    PublishLocked();
  }

 private:
  void PublishLocked() {
    status_.supervisor_heartbeat += 1;
    writer_.Publish(status_, runtime::MonotonicNowNs());
  }

  ipc::LatestWriter<ipc::SupervisorStatus> writer_;
  ipc::SupervisorStatus status_{};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

// The processes the replay runs, from the deployment: those of --run, else all but the clock master, the
// rank-0 processes (drivers), the recorder and the writers of the input channels (their messages are played
// back instead). Fills res.started and res.silenced; the --arg extras go to the processes named.
std::vector<daemon::ProcessConfig> ChooseProcesses(const ReplayOptions& o,
                                                   const daemon::DeploymentConfig& dep, const Recording& rec,
                                                   ReplayResult& res) {
  std::set<std::string> silenced;
  for (const auto& p : dep.processes)
    if (p.clock_master || p.rank == 0 || p.name == "record") silenced.insert(p.name);
  for (const auto& input : o.inputs) {
    auto it = rec.channels.find(input);
    if (it != rec.channels.end() && !it->second.writer.empty()) silenced.insert(it->second.writer);
  }
  std::vector<daemon::ProcessConfig> run;
  for (const auto& p : dep.processes) {
    const bool chosen = o.run.empty() ? silenced.count(p.name) == 0 : Contains(o.run, p.name);
    if (chosen) {
      run.push_back(p);
      res.started.push_back(p.name);
    } else {
      res.silenced.push_back(p.name);
    }
  }
  for (const auto& r : o.run)
    if (!Contains(res.started, r)) throw ReplayError("--run " + r + ": the deployment has no process of that name");
  if (run.empty()) throw ReplayError("no process to run (every process of the deployment is silenced)");
  for (const auto& extra : o.extra_args) {
    const auto colon = extra.find(':');
    bool found = false;
    for (auto& p : run) {
      if (colon != std::string::npos && p.name == extra.substr(0, colon)) {
        p.args.push_back(extra.substr(colon + 1));
        found = true;
      }
    }
    if (!found) throw ReplayError("--arg " + extra + ": expected NAME:ARG with NAME one of the started processes (" +
                                  Join(res.started) + ")");
  }
  return run;
}

// The recorded channels the replay plays back (inputs: --input, filtered by --channels) and captures
// (outputs: those the running processes wrote). Fills res.injected and res.outputs.
struct Channels {
  std::vector<const RecordedChannel*> inputs, outputs;
};

Channels ChooseChannels(const ReplayOptions& o, const Recording& rec, ReplayResult& res) {
  Channels ch;
  for (const auto& [name, c] : rec.channels) {
    if (c.kind != "latest" || SystemChannel(name) || c.messages.empty()) continue;
    const bool by_running = !c.writer.empty() && Contains(res.started, c.writer);
    if (by_running) {
      ch.outputs.push_back(&c);
      res.outputs.push_back(name);
    } else if (Contains(o.inputs, name) && Matches(o.channel_globs, name)) {
      ch.inputs.push_back(&c);
      res.injected.push_back(name);
    }
  }
  if (ch.inputs.empty())
    throw ReplayError("no channel to inject (recorded channels: " + [&] {
      std::vector<std::string> n;
      for (const auto& [k, v] : rec.channels) n.push_back(k);
      return Join(n);
    }() + ")");
  return ch;
}

// The replay's grid of simulated time: step dt (--step, else the recorded clock master's period), origin (0
// on the lockstep clock, else a grid point at or before the first input message), the replayed window [begin,
// end].
struct Timeline {
  int64_t dt = 0, origin = 0, begin = 0, end = 0;
};

Timeline MakeTimeline(const ReplayOptions& o, const daemon::DeploymentConfig& dep,
                      const std::vector<const RecordedChannel*>& inputs, bool exact_clock) {
  double master_rate = 0;
  for (const auto& p : dep.processes)
    if (p.clock_master) master_rate = p.rate_hz;
  Timeline tl;
  tl.dt = o.step_ms > 0 ? static_cast<int64_t>(std::llround(o.step_ms * 1e6))
                        : static_cast<int64_t>(std::llround(1e9 / (master_rate > 0 ? master_rate : 1000)));
  const int64_t dt = tl.dt;
  int64_t first = INT64_MAX, last = INT64_MIN;
  for (auto* c : inputs) {
    first = std::min(first, c->messages.front().stamp_ns);
    last = std::max(last, c->messages.back().stamp_ns);
  }
  tl.origin = exact_clock ? 0 : first - ((first % dt) + dt) % dt;  // a grid point at or before it
  tl.begin = tl.origin + static_cast<int64_t>(std::llround(o.start_s * 1e9));
  tl.begin -= ((tl.begin - tl.origin) % dt + dt) % dt;
  tl.end = last;
  if (o.duration_s > 0)
    tl.end = std::min(tl.end, tl.begin + static_cast<int64_t>(std::llround(o.duration_s * 1e9)));
  if (tl.end < tl.begin) throw ReplayError("--start is beyond the end of the recording");
  return tl;
}

using ModeChanges = std::vector<std::pair<int64_t, uint32_t>>;  // (stamp, ipc::SafetyMode)

// The recorded supervisor.status timeline of a wall-clock recording (its stamps are on the recording's
// clock), so that the controllers are armed at the recorded instant.
ModeChanges RecordedModes(const Recording& rec) {
  ModeChanges modes;
  auto it = rec.channels.find("supervisor.status");
  if (it != rec.channels.end()) {
    for (const auto& m : it->second.messages) {
      ipc::SupervisorStatus st;
      std::memcpy(&st, m.bytes.data(), sizeof(st));
      modes.emplace_back(m.stamp_ns, static_cast<uint32_t>(st.mode));
    }
  }
  return modes;
}

// An input recorded only from after the arming while earlier publications existed (its first recorded
// sequence number is not 1): what the controllers saw at their arming (the stand-up starts from the pose
// measured then) is not in the file, and the replay gives them the first recorded message instead. The
// recorder attaches to every channel before the arming (tools/record/recorder.cpp); this catches files
// recorded otherwise (a recorder started late, `--channels` without supervisor.status). An input whose
// first publication came after the arming (the Go2 driver waits for the robot's first state) is complete.
void WarnInputsRecordedAfterArming(const ModeChanges& modes,
                                   const std::vector<const RecordedChannel*>& inputs,
                                   std::vector<std::string>& warnings) {
  int64_t armed_at = INT64_MIN;
  for (const auto& [stamp, m] : modes) {
    if (m == static_cast<uint32_t>(ipc::SafetyMode::kArmed) ||
        m == static_cast<uint32_t>(ipc::SafetyMode::kRunning)) {
      armed_at = stamp;
      break;
    }
  }
  for (auto* c : inputs) {
    if (armed_at != INT64_MIN && c->messages.front().stamp_ns > armed_at && c->messages.front().seq > 1) {
      std::ostringstream w;
      w.precision(3);
      w << std::fixed << "the recorded " << c->name << " begins "
        << static_cast<double>(c->messages.front().stamp_ns - armed_at) / 1e9
        << " s after the stack was armed, at seq " << c->messages.front().seq
        << ": what the controllers saw at their arming is not in the recording and is not reproduced";
      warnings.push_back(w.str());
    }
  }
}

// The recorded mode at each instant (RUNNING throughout without a timeline). At() is called with
// non-decreasing times: a cursor walks the changes once.
class ModeTimeline {
 public:
  explicit ModeTimeline(ModeChanges modes) : modes_(std::move(modes)) {}
  ipc::SafetyMode At(int64_t t) {
    ipc::SafetyMode m = modes_.empty() ? ipc::SafetyMode::kRunning : ipc::SafetyMode::kStandby;
    if (cursor_ > 0) m = static_cast<ipc::SafetyMode>(modes_[cursor_ - 1].second);
    while (cursor_ < modes_.size() && modes_[cursor_].first <= t) {
      m = static_cast<ipc::SafetyMode>(modes_[cursor_].second);
      ++cursor_;
    }
    return m;
  }

 private:
  ModeChanges modes_;
  std::size_t cursor_ = 0;
};

// The command line of a started process: the private stack, the lockstep clock, its rate and rank.
std::vector<std::string> ChildArgs(const std::string& stack, const daemon::ProcessConfig& p) {
  std::vector<std::string> a{"--stack", stack, "--name", p.name, "--clock", "lockstep"};
  if (p.rate_hz > 0) {
    std::ostringstream r;
    r << p.rate_hz;
    a.insert(a.end(), {"--rate", r.str()});
  }
  a.insert(a.end(), {"--rank", std::to_string(p.rank)});
  return a;
}

// Starts every process, their output going to log_path if one is given (they inherit stdout/stderr at fork,
// so the replayer's own are pointed there for the fork and restored after).
void StartAll(daemon::ProcessManager& pm, const std::string& log_path) {
  int saved_out = -1, saved_err = -1;
  if (!log_path.empty()) {
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw ReplayError("cannot write the log " + log_path);
    std::fflush(stdout);
    std::fflush(stderr);
    saved_out = ::dup(1);
    saved_err = ::dup(2);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
  }
  pm.StartAll(runtime::MonotonicNowNs());
  if (saved_out >= 0) {
    ::dup2(saved_out, 1);
    ::dup2(saved_err, 2);
    ::close(saved_out);
    ::close(saved_err);
  }
  for (const auto& c : pm.children())
    if (c.state == ipc::SupervisedState::kFailed)
      throw ReplayError("cannot start " + c.config.name + ": " + c.reason);
}

// Waits for every process to declare itself ready (health state running), as the supervisor does; throws if
// one exits, on an interrupt, or after the start-up timeout.
void WaitUntilReady(daemon::ProcessManager& pm, const std::vector<daemon::ProcessConfig>& run,
                    const std::string& stack, const ReplayOptions& o) {
  std::vector<std::unique_ptr<ipc::LatestReader<ipc::ProcessHealth>>> health;
  for (const auto& p : run)
    health.push_back(std::make_unique<ipc::LatestReader<ipc::ProcessHealth>>(stack, "health." + p.name));
  const int64_t wait_start = runtime::MonotonicNowNs();
  for (;;) {
    std::size_t ready = 0;
    for (std::size_t i = 0; i < run.size(); ++i) {
      ipc::ProcessHealth h{};
      if (health[i]->Read(&h) && h.pid == pm.children()[i].pid && h.state == ipc::ProcessState::kRunning) ++ready;
    }
    if (ready == run.size()) return;
    for (const auto& e : pm.Reap(runtime::MonotonicNowNs()))
      throw ReplayError(run[static_cast<std::size_t>(e.index)].name + " " + e.description + " during start-up" +
                        (o.log_path.empty() ? std::string() : " (its output: " + o.log_path + ")"));
    if (runtime::StopRequested().load()) throw ReplayError("interrupted");
    if (runtime::MonotonicNowNs() - wait_start > static_cast<int64_t>(o.startup_timeout_s * 1e9))
      throw ReplayError("the processes did not all start within " + std::to_string(o.startup_timeout_s) + " s");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

// The recorded inputs, published into the stack as the clock reaches their stamps, and the taps on the
// outputs, whose new messages are kept after each step.
class Playback {
 public:
  Playback(const std::string& stack, const Channels& ch)
      : inputs_(ch.inputs), outputs_(ch.outputs), cursor_(inputs_.size(), 0) {
    for (auto* c : inputs_) injectors_.push_back(MakeInjector(*c->layout, stack, c->name));
  }

  // Output taps: after the processes created their segments (before declaring themselves ready).
  void OpenTaps(const std::string& stack, std::vector<std::string>& warnings) {
    for (auto* c : outputs_) {
      std::string why;
      auto tap = record::ChannelTap::Open(stack, c->name, &why);
      if (!tap) {
        warnings.push_back("output " + c->name + " cannot be read in the replay: " + why);
      }
      taps_.push_back(std::move(tap));
    }
  }

  // Publishes every recorded input message with stamp <= t not yet published.
  void InjectUpTo(int64_t t, ReplayResult& res) {
    for (std::size_t i = 0; i < inputs_.size(); ++i) {
      const auto& msgs = inputs_[i]->messages;
      while (cursor_[i] < msgs.size() && msgs[cursor_[i]].stamp_ns <= t) {
        injectors_[i]->Publish(msgs[cursor_[i]].bytes);
        ++cursor_[i];
        ++res.injected_messages;
      }
    }
  }

  // Keeps every new message of the outputs in res.replayed.
  void Capture(ReplayResult& res) {
    for (std::size_t k = 0; k < outputs_.size(); ++k) {
      if (!taps_[k]) continue;
      buffer_.resize(taps_[k]->info().message_size);
      while (taps_[k]->Next(buffer_.data())) {
        ipc::MsgHeader h;
        std::memcpy(&h, buffer_.data(), sizeof(h));
        res.replayed[outputs_[k]->name].push_back(RecordedMessage{h.stamp_ns, h.seq, h.writer_id, buffer_});
      }
    }
  }

  // Outputs published more than once within one step: the messages in between were not seen.
  void WarnSkipped(std::vector<std::string>& warnings) const {
    for (std::size_t k = 0; k < outputs_.size(); ++k)
      if (taps_[k] && taps_[k]->skipped() > 0)
        warnings.push_back("output " + outputs_[k]->name + ": " + std::to_string(taps_[k]->skipped()) +
                           " publications were overwritten within one step (not compared)");
  }

 private:
  std::vector<const RecordedChannel*> inputs_, outputs_;
  std::vector<std::unique_ptr<Injector>> injectors_;
  std::vector<std::size_t> cursor_;  // per input: the next message to publish
  std::vector<std::unique_ptr<record::ChannelTap>> taps_;
  std::string buffer_;
};

}  // namespace

ReplayResult Replay(const ReplayOptions& o) {
  auto log = [&](const std::string& line) {
    if (o.log) o.log(line);
  };
  ReplayResult res;
  LoadOptions lo;
  lo.allow_damaged = o.allow_damaged;
  res.recording = LoadRecording(o.recording, lo);
  const Recording& rec = res.recording;
  res.warnings = rec.warnings;
  res.exact_clock = rec.lockstep();
  const daemon::DeploymentConfig dep = LoadDeployment(o, rec);
  const std::vector<daemon::ProcessConfig> run = ChooseProcesses(o, dep, rec, res);
  const Channels ch = ChooseChannels(o, rec, res);
  log("running " + Join(res.started) + "; not started: " + Join(res.silenced));
  log("injecting " + Join(res.injected) + "; capturing " + Join(res.outputs));
  const Timeline tl = MakeTimeline(o, dep, ch.inputs, res.exact_clock);
  res.from_ns = tl.begin;
  res.to_ns = tl.end;

  // The stack. The mode: RUNNING on the lockstep clock (simulated time starts only once the stack is armed);
  // for a wall-clock recording the recorded supervisor.status timeline.
  const std::string stack = o.stack.empty() ? "replay" + std::to_string(::getpid()) : o.stack;
  ipc::UnlinkStack(stack);
  runtime::LockstepMaster master(stack, tl.begin,
                                 3600'000'000'000LL);  // never evict: a replay waits for everyone
  Playback playback(stack, ch);
  ModeChanges modes;
  if (!res.exact_clock) {
    modes = RecordedModes(rec);
    if (modes.empty())
      res.warnings.push_back("no supervisor.status recorded: the controllers are armed throughout");
    WarnInputsRecordedAfterArming(modes, ch.inputs, res.warnings);
  }
  ModeTimeline mode(std::move(modes));
  StatusHeartbeat status(stack, mode.At(tl.begin), static_cast<uint32_t>(run.size()), rec.path);
  daemon::ProcessManager pm(run, o.bin_dir,
                            [&](const daemon::ProcessConfig& p) { return ChildArgs(stack, p); });
  struct Cleanup {
    daemon::ProcessManager& pm;
    runtime::LockstepMaster& master;
    std::string stack;
    ~Cleanup() {
      master.Stop();
      pm.StopAll(5.0);
      ipc::UnlinkStack(stack);
    }
  } cleanup{pm, master, stack};
  StartAll(pm, o.log_path);
  WaitUntilReady(pm, run, stack, o);
  // Ready comes just before a process's loop; time must not start until every loop waits for its first
  // cycle, or a process descheduled in between (a loaded machine) would begin late and miss cycles.
  if (std::string late; !master.WaitForParked(static_cast<int64_t>(o.startup_timeout_s * 1e9), &late))
    throw ReplayError("ready, but not waiting for their first cycle within " +
                      std::to_string(o.startup_timeout_s) + " s: " + late);
  log("all " + std::to_string(run.size()) + " processes ready; replaying " +
      std::to_string(static_cast<double>(tl.end - tl.begin) / 1e9) +
      " s from t = " + std::to_string(static_cast<double>(tl.begin - tl.origin) / 1e9) + " s");
  playback.OpenTaps(stack, res.warnings);

  // The loop: inputs due at t, then the step to t, then what the processes published.
  const int64_t wall_start = runtime::MonotonicNowNs();
  for (int64_t t = tl.begin; t <= tl.end; t += tl.dt) {
    if (runtime::StopRequested().load()) throw ReplayError("interrupted");
    playback.InjectUpTo(t, res);
    status.SetMode(mode.At(t));
    if (!master.AdvanceTo(t)) throw ReplayError("interrupted");
    ++res.steps;
    playback.Capture(res);
    if (res.steps % 100 == 0) {
      for (const auto& e : pm.Reap(runtime::MonotonicNowNs()))
        throw ReplayError(run[static_cast<std::size_t>(e.index)].name + " " + e.description + " at t = " +
                          std::to_string(static_cast<double>(t - tl.origin) / 1e9) + " s of the recording");
    }
    if (o.speed > 0) {
      const int64_t due =
          wall_start + static_cast<int64_t>(static_cast<double>(t + tl.dt - tl.begin) / o.speed);
      runtime::WallClock().WaitUntil(due);
    }
  }
  res.wall_s = static_cast<double>(runtime::MonotonicNowNs() - wall_start) / 1e9;
  playback.WarnSkipped(res.warnings);
  const uint64_t evicted = master.evictions();
  if (evicted > 0) res.warnings.push_back(std::to_string(evicted) + " lockstep evictions during the replay");
  return res;
}

std::vector<ChannelComparison> CompareOutputs(const ReplayResult& r, const CompareOptions& options,
                                              const std::vector<std::string>& channels) {
  std::vector<ChannelComparison> out;
  static const std::vector<RecordedMessage> kNone;
  for (const auto& name : r.outputs) {
    if (!channels.empty() && !Contains(channels, name)) continue;
    const RecordedChannel& c = r.recording.channels.at(name);
    auto it = r.replayed.find(name);
    out.push_back(Compare(name, *c.layout, c.messages, it == r.replayed.end() ? kNone : it->second, r.from_ns,
                          r.to_ns, options));
  }
  return out;
}

}  // namespace locomanip::replay

#include "tools/record/recorder.hpp"

#include <fnmatch.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "daemon/runtime/clock.hpp"
#include "ipc/message.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/segment.hpp"
#include "record/channel_tap.hpp"
#include "record/message_codec.hpp"
#include "tools/common/json_writer.hpp"

namespace locomanip::record {
namespace {

int64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

std::string JoinCommandLine(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) {
    if (!s.empty()) s += ' ';
    if (a.find_first_of(" \t\"'\\$") == std::string::npos && !a.empty()) {
      s += a;
    } else {
      s += '\'';
      for (char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
      s += '\'';
    }
  }
  return s;
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("--config-file " + path + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

uint64_t SegmentInode(const std::string& stack, const std::string& channel) {
  struct stat st {};
  const std::string file = "/dev/shm" + ipc::SegmentPath(stack, channel);
  return ::stat(file.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_ino) : 0;
}

struct Recorded {
  std::unique_ptr<ChannelTap> tap;
  const MessageLayout* layout = nullptr;
  uint16_t mcap_channel = 0;
  ChannelSummary summary;
  uint64_t lost_before = 0;  // of taps replaced after the segment was re-created
  uint64_t skipped_before = 0;
};

class Session {
 public:
  explicit Session(const RecorderOptions& o) : o_(o), writer_(o.output, o.writer) {
    WriteStartMetadata();
    start_ = runtime::MonotonicNowNs();
    next_scan_ = start_;
    last_flush_ = start_;
  }

  // One poll: a scan for new channels when due, every channel read once, the open chunk written when due.
  //
  // While the stack's supervisor says STARTING or STANDBY the scan runs at every poll, and once more right
  // after the poll that first sees it past them (ARMED): every process creates its channels before it
  // declares itself ready and the supervisor arms only when all are, so every channel then is in the file
  // from before the controllers were armed. With only the periodic rescan, a channel created just after a
  // scan was picked up up to rescan_period_s later — on the wall clock after the arming — and a replay could
  // not know when the controllers had been armed nor what they saw then (tools/replay/README.md, "Wall-clock
  // recordings").
  void Step() {
    const int64_t now = runtime::MonotonicNowNs();
    const bool starting = StackStarting();
    if (now >= next_scan_ || starting) {
      Scan();
      next_scan_ = now + static_cast<int64_t>(o_.rescan_period_s * 1e9);
    }
    PollAll();
    if (starting && !StackStarting()) {
      Scan();
      PollAll();
    }
    const auto flush_ns = static_cast<int64_t>(o_.flush_period_s * 1e9);
    if (flush_ns > 0 && now - last_flush_ >= flush_ns) {
      writer_.FlushChunk();
      last_flush_ = now;
    }
  }

  RecordSummary Run() {
    const auto dur_ns = static_cast<int64_t>(o_.duration_s * 1e9);
    std::string reason;
    for (;;) {
      const int64_t now = runtime::MonotonicNowNs();
      if (o_.stop && o_.stop()) reason = "signal";
      if (reason.empty() && o_.duration_s > 0 && now - start_ >= dur_ns) reason = "duration";
      if (!reason.empty()) break;
      Step();
      std::this_thread::sleep_for(std::chrono::duration<double>(o_.poll_period_s));
    }
    return Finish(reason);
  }

  RecordSummary Finish(const std::string& reason) {
    // A last scan and poll after the decision to stop, so what was published up to now is in the file.
    Scan();
    PollAll();
    RecordSummary s;
    s.output = o_.output;
    s.stop_reason = reason;
    s.duration_s = static_cast<double>(runtime::MonotonicNowNs() - start_) / 1e9;
    for (auto& [name, r] : recorded_) {
      r.summary.lost = r.lost_before + r.tap->lost();
      r.summary.skipped = r.skipped_before + r.tap->skipped();
      s.channels.push_back(r.summary);
      s.messages += r.summary.messages;
    }
    for (const auto& [name, why] : rejected_) s.not_recorded.push_back(name + ": " + why);
    WriteEndMetadata(s);
    writer_.Close();
    s.bytes = writer_.stats().bytes_written;
    return s;
  }

 private:
  void Log(const std::string& line) {
    if (o_.log) o_.log(line);
  }

  bool Selected(const std::string& channel) const {
    if (o_.channel_globs.empty()) return true;
    for (const auto& g : o_.channel_globs)
      if (::fnmatch(g.c_str(), channel.c_str(), 0) == 0) return true;
    return false;
  }

  void WriteStartMetadata() {
    writer_.AddMetadata("locomanip.build", {{"version", o_.version}, {"git_revision", o_.git_revision}});
    char host[256] = {};
    ::gethostname(host, sizeof(host) - 1);
    writer_.AddMetadata(
        "locomanip.recording",
        {{"command_line", JoinCommandLine(o_.command_line)},
         {"stack", o_.stack},
         {"host", host},
         {"pid", std::to_string(::getpid())},
         {"start_monotonic_ns", std::to_string(runtime::MonotonicNowNs())},
         {"start_realtime_ns", std::to_string(RealtimeNs())},
         {"channel_globs", JoinCommandLine(o_.channel_globs)},
         {"time_base",
          "log_time = MsgHeader.stamp_ns (CLOCK_MONOTONIC, or simulated time on the lockstep clock); "
          "publish_time = CLOCK_MONOTONIC when the recorder read the message; sequence = "
          "MsgHeader.seq mod 2^32"}});
    for (const auto& path : o_.config_files)
      writer_.AddMetadata("locomanip.config_file", {{"path", path}, {"content", ReadWholeFile(path)}});
    if (!o_.deployment.empty()) writer_.AddMetadata("locomanip.deployment", o_.deployment);
  }

  void WriteEndMetadata(const RecordSummary& s) {
    StringMap m{{"stop_reason", s.stop_reason},
                {"duration_s", std::to_string(s.duration_s)},
                {"messages", std::to_string(s.messages)}};
    for (const auto& c : s.channels) {
      m[c.channel + ".messages"] = std::to_string(c.messages);
      m[c.channel + ".lost"] = std::to_string(c.lost);
      m[c.channel + ".skipped"] = std::to_string(c.skipped);
    }
    for (const auto& n : s.not_recorded)
      m["not_recorded." + n.substr(0, n.find(':'))] = n.substr(n.find(':') + 2);
    writer_.AddMetadata("locomanip.recording_summary", m);
  }

  uint16_t SchemaFor(const MessageLayout* layout) {
    auto it = schemas_.find(layout);
    if (it != schemas_.end()) return it->second;
    const uint16_t id = writer_.AddSchema(layout->type_name, "jsonschema", JsonSchema(*layout));
    schemas_[layout] = id;
    return id;
  }

  void Scan() {
    for (const std::string& channel : ipc::ListChannels(o_.stack)) {
      if (!Selected(channel)) continue;
      auto rec = recorded_.find(channel);
      if (rec != recorded_.end()) {
        // Re-created segment (the stack restarted): follow the new one if it has the same type.
        const uint64_t ino = SegmentInode(o_.stack, channel);
        if (ino == 0 || ino == rec->second.tap->inode()) continue;
        std::string why;
        auto tap = ChannelTap::Open(o_.stack, channel, &why);
        if (!tap || tap->info().layout_hash != rec->second.layout->layout_hash) continue;
        PollOne(rec->second);  // whatever is left in the old mapping
        rec->second.lost_before += rec->second.tap->lost();
        rec->second.skipped_before += rec->second.tap->skipped();
        rec->second.tap = std::move(tap);
        Log("re-attached " + channel + " (segment re-created)");
        continue;
      }
      if (rejected_.count(channel) != 0) continue;
      std::string why;
      auto tap = ChannelTap::Open(o_.stack, channel, &why);
      if (!tap) {
        if (why.find("not initialised yet") == std::string::npos &&
            why.find("cannot open") == std::string::npos) {
          rejected_[channel] = why;
          Log("not recording " + channel + ": " + why);
        }
        continue;
      }
      const TapInfo& info = tap->info();
      const MessageLayout* layout = FindMessageLayout(info.type_name);
      if (layout == nullptr || layout->layout_hash != info.layout_hash || layout->size != info.message_size) {
        rejected_[channel] = layout == nullptr ? "type " + info.type_name + " has no field table in record/"
                                               : "type " + info.type_name +
                                                     " has another layout in this build (segment hash " +
                                                     LayoutHashText(info.layout_hash) + ", ours " +
                                                     LayoutHashText(layout->layout_hash) + ")";
        Log("not recording " + channel + ": " + rejected_[channel]);
        continue;
      }
      Recorded r;
      r.layout = layout;
      const bool ring = info.kind == ipc::SegmentKind::kRing;
      r.mcap_channel = writer_.AddChannel(SchemaFor(layout), channel, "json",
                                          {{"type_name", info.type_name},
                                           {"type_version", std::to_string(layout->version)},
                                           {"layout_hash", LayoutHashText(info.layout_hash)},
                                           {"message_size", std::to_string(info.message_size)},
                                           {"kind", ring ? "ring" : "latest"},
                                           {"capacity", std::to_string(info.capacity)},
                                           {"segment", info.path}});
      r.summary.channel = channel;
      r.summary.type_name = info.type_name;
      r.summary.kind = ring ? "ring" : "latest";
      r.tap = std::move(tap);
      Log("recording " + channel + " (" + info.type_name + ", " + r.summary.kind + ")");
      recorded_.emplace(channel, std::move(r));
    }
  }

  // The supervisor's last recorded mode is STARTING or STANDBY (false without a recorded supervisor.status: a
  // stack without a supervisor, or one not selected by --channels, is scanned only periodically).
  bool StackStarting() const {
    return supervisor_mode_ == static_cast<int>(ipc::SafetyMode::kStarting) ||
           supervisor_mode_ == static_cast<int>(ipc::SafetyMode::kStandby);
  }

  void PollOne(Recorded& r) {
    const uint32_t size = r.tap->info().message_size;
    buffer_.resize(size);
    // A ring is drained up to its capacity per poll (a writer faster than us cannot keep us here forever).
    const uint32_t budget = r.tap->info().kind == ipc::SegmentKind::kRing ? r.tap->info().capacity : 1;
    for (uint32_t i = 0; i < budget && r.tap->Next(buffer_.data()); ++i) {
      ipc::MsgHeader h;
      std::memcpy(&h, buffer_.data(), sizeof(h));
      const int64_t read_ns = runtime::MonotonicNowNs();
      json_.clear();
      EncodeJson(*r.layout, buffer_.data(), &json_);
      writer_.WriteMessage(r.mcap_channel, static_cast<uint32_t>(h.seq),
                           static_cast<uint64_t>(std::max<int64_t>(h.stamp_ns, 0)),
                           static_cast<uint64_t>(read_ns), json_);
      if (r.summary.channel == "supervisor.status" && size == sizeof(ipc::SupervisorStatus) &&
          r.summary.type_name == ipc::SupervisorStatus::kTypeName) {
        ipc::SupervisorStatus st;
        std::memcpy(&st, buffer_.data(), sizeof(st));
        supervisor_mode_ = static_cast<int>(st.mode);
      }
      if (r.summary.messages == 0) r.summary.first_seq = h.seq;
      r.summary.last_seq = h.seq;
      ++r.summary.messages;
    }
  }

  void PollAll() {
    for (auto& [name, r] : recorded_) PollOne(r);
  }

  const RecorderOptions o_;
  McapWriter writer_;
  int64_t start_ = 0, next_scan_ = 0, last_flush_ = 0;
  int supervisor_mode_ = -1;  // ipc::SafetyMode of the newest supervisor.status read, -1 none yet
  std::map<std::string, Recorded> recorded_;
  std::map<std::string, std::string> rejected_;
  std::map<const MessageLayout*, uint16_t> schemas_;
  std::string buffer_;
  std::string json_;
};

}  // namespace

RecordSummary Record(const RecorderOptions& options) {
  for (const auto& path : options.config_files) ReadWholeFile(path);  // fail before creating the output
  Session s(options);
  return s.Run();
}

struct Recorder::Impl {
  explicit Impl(const RecorderOptions& o) : session(o) {}
  Session session;
};

Recorder::Recorder(const RecorderOptions& options) {
  for (const auto& path : options.config_files) ReadWholeFile(path);
  impl_ = std::make_unique<Impl>(options);
}
Recorder::~Recorder() = default;
void Recorder::Step() { impl_->session.Step(); }
RecordSummary Recorder::Finish(const std::string& stop_reason) { return impl_->session.Finish(stop_reason); }

std::string SummaryText(const RecordSummary& s) {
  std::ostringstream os;
  char line[512];
  std::snprintf(line, sizeof(line),
                "recorded %llu messages on %zu channels in %.1f s to %s (%.1f MB), stopped by %s\n",
                static_cast<unsigned long long>(s.messages), s.channels.size(), s.duration_s,
                s.output.c_str(), static_cast<double>(s.bytes) / 1e6, s.stop_reason.c_str());
  os << line;
  std::snprintf(line, sizeof(line), "  %-24s %-28s %-6s %10s %8s %8s\n", "channel", "type", "kind",
                "messages", "lost", "skipped");
  os << line;
  for (const auto& c : s.channels) {
    std::snprintf(line, sizeof(line), "  %-24s %-28s %-6s %10llu %8llu %8llu\n", c.channel.c_str(),
                  c.type_name.c_str(), c.kind.c_str(), static_cast<unsigned long long>(c.messages),
                  static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.skipped));
    os << line;
  }
  for (const auto& n : s.not_recorded) os << "  not recorded: " << n << "\n";
  return os.str();
}

std::string SummaryJson(const RecordSummary& s) {
  tools::JsonWriter j;
  j.BeginObject();
  j.Field("output", s.output);
  j.Field("stop_reason", s.stop_reason);
  j.Field("duration_s", s.duration_s);
  j.Field("messages", s.messages);
  j.Field("bytes", s.bytes);
  j.Key("channels").BeginArray();
  for (const auto& c : s.channels) {
    j.BeginObject();
    j.Field("channel", c.channel);
    j.Field("type", c.type_name);
    j.Field("kind", c.kind);
    j.Field("messages", c.messages);
    j.Field("lost", c.lost);
    j.Field("skipped", c.skipped);
    j.Field("first_seq", c.first_seq);
    j.Field("last_seq", c.last_seq);
    j.EndObject();
  }
  j.EndArray();
  j.Key("not_recorded").BeginArray();
  for (const auto& n : s.not_recorded) j.Value(n);
  j.EndArray();
  j.EndObject();
  return j.str();
}

}  // namespace locomanip::record

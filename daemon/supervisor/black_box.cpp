#include "daemon/supervisor/black_box.hpp"

#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "daemon/runtime/clock.hpp"
#include "ipc/message.hpp"
#include "ipc/segment.hpp"
#include "record/mcap_writer.hpp"
#include "record/message_codec.hpp"

namespace locomanip::daemon {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_dump_signal{false};
void OnDumpSignal(int) {
  g_dump_signal.store(true);
}

int64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

uint64_t SegmentInode(const std::string& stack, const std::string& channel) {
  struct stat st {};
  const std::string file = "/dev/shm" + ipc::SegmentPath(stack, channel);
  return ::stat(file.c_str(), &st) == 0 ? static_cast<uint64_t>(st.st_ino) : 0;
}

// "blackbox-<stack>-": the files of one stack, whose names sort by time (local time, ms).
std::string FilePrefix(const std::string& stack) {
  return "blackbox-" + stack + "-";
}

std::string FileName(const std::string& stack, int64_t realtime_ns, int n) {
  const time_t secs = static_cast<time_t>(realtime_ns / 1'000'000'000);
  tm local{};
  localtime_r(&secs, &local);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", &local);
  char ms[8];
  std::snprintf(ms, sizeof(ms), ".%03d", static_cast<int>((realtime_ns / 1'000'000) % 1000));
  return FilePrefix(stack) + stamp + ms + (n > 1 ? "-" + std::to_string(n) : std::string()) + ".mcap";
}

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// The writer thread yields to everything else: nice 19 under SCHED_OTHER, whatever the supervisor runs at.
void LowerThisThreadsPriority() {
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
}

}  // namespace

void InstallBlackBoxSignalHandler() {
  struct sigaction sa {};
  sa.sa_handler = OnDumpSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGUSR1, &sa, nullptr);
}

bool TakeBlackBoxSignal() {
  return g_dump_signal.exchange(false);
}

BlackBox::BlackBox(const BlackBoxConfig& config, BlackBoxContext context)
    : config_(config), context_(std::move(context)), window_ns_(static_cast<int64_t>(config.seconds * 1e9)) {}

BlackBox::~BlackBox() {
  if (writer_.joinable()) writer_.join();
}

void BlackBox::Scan() {
  std::string attached, refused;
  for (const std::string& channel : ipc::ListChannels(context_.stack)) {
    if (refused_.count(channel) != 0) continue;
    auto found =
        std::find_if(tracks_.begin(), tracks_.end(), [&](const auto& t) { return t->name == channel; });
    if (found != tracks_.end()) {
      // A re-created segment (a restarted process): follow the new one, same history, if it has the same
      // type.
      Track& t = **found;
      const uint64_t ino = SegmentInode(context_.stack, channel);
      if (ino == 0 || ino == t.tap->inode()) continue;
      std::string why;
      auto tap = record::ChannelTap::Open(context_.stack, channel, &why);
      if (!tap || tap->info().layout_hash != t.info.layout_hash) continue;
      Sample(t, runtime::MonotonicNowNs());  // what is left in the old mapping
      t.lost_before += t.tap->lost();
      t.skipped_before += t.tap->skipped();
      t.tap = std::move(tap);
      continue;
    }
    std::string why;
    auto tap = record::ChannelTap::Open(context_.stack, channel, &why);
    if (!tap) {
      // Not initialised yet / gone meanwhile: try again at the next scan. Mailboxes and clocks are not
      // recorded.
      if (why.find("not initialised yet") == std::string::npos &&
          why.find("cannot open") == std::string::npos) {
        refused_[channel] = why;
      }
      continue;
    }
    const record::TapInfo& info = tap->info();
    const record::MessageLayout* layout = record::FindMessageLayout(info.type_name);
    if (layout == nullptr || layout->layout_hash != info.layout_hash || layout->size != info.message_size) {
      refused_[channel] = layout == nullptr ? "type " + info.type_name + " has no field table in record/"
                                            : "type " + info.type_name + " has another layout in this build";
      refused += " " + channel + " (" + refused_[channel] + ")";
      continue;
    }
    const bool ring = info.kind == ipc::SegmentKind::kRing;
    const double slots_latest =
        std::ceil((config_.seconds + config_.after_s) * context_.supervisor_rate_hz) + 2;
    const uint32_t capacity =
        ring ? static_cast<uint32_t>(config_.ring_messages) : static_cast<uint32_t>(slots_latest);
    const std::size_t bytes = static_cast<std::size_t>(capacity) * (info.message_size + sizeof(int64_t));
    if (static_cast<double>(reserved_ + bytes) > config_.max_mb * 1e6) {
      refused_[channel] = "the black box's memory bound (max_mb " + Num(config_.max_mb) +
                          ") is reached: " + std::to_string(capacity) + " slots of " +
                          std::to_string(info.message_size) + " B do not fit";
      refused += " " + channel + " (memory bound)";
      continue;
    }
    auto t = std::make_unique<Track>();
    t->name = channel;
    t->layout = layout;
    t->info = info;
    t->capacity = capacity;
    t->data.assign(static_cast<std::size_t>(capacity) * info.message_size, 0);  // touched: committed now
    t->read_ns.assign(capacity, 0);
    t->tap = std::move(tap);
    reserved_ += bytes;
    scratch_.resize(std::max<std::size_t>(scratch_.size(), info.message_size));
    attached += " " + channel;
    tracks_.push_back(std::move(t));
  }
  if (!attached.empty() || !refused.empty()) {
    char total[96];
    std::snprintf(total, sizeof(total), "; %zu channels, %.1f MB reserved of max_mb %.0f", tracks_.size(),
                  static_cast<double>(reserved_) / 1e6, config_.max_mb);
    attach_report_ += (attach_report_.empty() ? "" : "\n") + std::string("black box:") +
                      (attached.empty() ? "" : " attached" + attached) +
                      (refused.empty() ? "" : " not kept:" + refused) + total;
  }
}

void BlackBox::Sample(Track& t, int64_t now_ns) {
  const uint32_t size = t.info.message_size;
  // A ring is drained up to its own capacity per cycle; a latest channel yields at most its newest message.
  const uint32_t budget = t.info.kind == ipc::SegmentKind::kRing ? t.info.capacity : 1;
  for (uint32_t i = 0; i < budget && t.tap->Next(scratch_.data()); ++i) {
    const std::size_t slot = static_cast<std::size_t>(t.pushed % t.capacity);
    if (t.pushed >= t.capacity && t.read_ns[slot] >= now_ns - window_ns_) ++t.evicted_in_window;
    std::memcpy(t.data.data() + slot * size, scratch_.data(), size);
    t.read_ns[slot] = now_ns;
    ++t.pushed;
  }
}

void BlackBox::Poll(int64_t now_ns) {
  if (!enabled()) return;
  if (writing_) {
    if (!written_.load(std::memory_order_acquire)) return;  // the writer owns the history
    writer_.join();
    writing_ = false;
    written_.store(false);
    finished_ = result_;
  }
  if (now_ns >= next_scan_ns_) {
    Scan();
    next_scan_ns_ = now_ns + 1'000'000'000;
  }
  for (auto& t : tracks_) Sample(*t, now_ns);
  if (pending_ && now_ns >= pending_->write_at_ns) StartWriter(now_ns);
}

bool BlackBox::Trigger(int64_t now_ns, const std::string& trigger, const std::string& reason,
                       int64_t stack_clock_ns, std::string* why) {
  if (!enabled()) {
    if (why) *why = "the black box is disabled (black_box.seconds: 0)";
    return false;
  }
  if (pending_ || writing_) {
    if (why) *why = "a dump is already " + std::string(pending_ ? "pending" : "being written");
    return false;
  }
  Pending p;
  p.trigger_ns = now_ns;
  p.write_at_ns = now_ns + static_cast<int64_t>(config_.after_s * 1e9);
  p.stack_clock_ns = stack_clock_ns;
  p.realtime_ns = RealtimeNs();
  p.trigger = trigger;
  p.reason = reason;
  pending_ = p;
  return true;
}

void BlackBox::StartWriter(int64_t now_ns) {
  const Pending p = *pending_;
  pending_.reset();
  writing_ = true;
  written_.store(false);
  // The window ends at trigger + after_s exactly (this cycle may be a little later), or now when flushed
  // early.
  const int64_t until_ns = std::min(now_ns, p.write_at_ns);
  writer_ = std::thread([this, p, until_ns] {
    LowerThisThreadsPriority();
    BlackBoxDump d = Write(p, until_ns);
    PruneOldFiles();
    result_ = std::move(d);
    written_.store(true, std::memory_order_release);
  });
}

std::optional<BlackBoxDump> BlackBox::TakeFinished() {
  std::optional<BlackBoxDump> out;
  out.swap(finished_);
  return out;
}

std::optional<BlackBoxDump> BlackBox::Flush(int64_t now_ns) {
  if (pending_ && !writing_) StartWriter(now_ns);
  if (writing_) {
    writer_.join();
    writing_ = false;
    written_.store(false);
    finished_ = result_;
  }
  return TakeFinished();
}

std::string BlackBox::TakeAttachReport() {
  std::string s;
  s.swap(attach_report_);
  return s;
}

BlackBoxDump BlackBox::Write(const Pending& p, int64_t until_ns) const {
  const int64_t t0 = runtime::MonotonicNowNs();
  BlackBoxDump d;
  d.trigger = p.trigger;
  d.reason = p.reason;
  const int64_t from_ns = p.trigger_ns - window_ns_;
  try {
    std::error_code ec;
    fs::create_directories(config_.dir, ec);
    std::string name = FileName(context_.stack, p.realtime_ns, 1);
    for (int n = 2; fs::exists(fs::path(config_.dir) / name); ++n)
      name = FileName(context_.stack, p.realtime_ns, n);
    d.path = fs::absolute(fs::path(config_.dir) / name).string();
    const std::string partial = d.path + ".partial";

    record::WriterOptions wo;
    wo.zstd_level = config_.zstd_level;
    wo.library = std::string("locomanip-supervisor black box ") + context_.version;
    record::McapWriter w(partial, wo);
    w.AddMetadata("locomanip.build",
                  {{"version", context_.version}, {"git_revision", context_.git_revision}});
    char host[256] = {};
    ::gethostname(host, sizeof(host) - 1);
    w.AddMetadata(
        "locomanip.recording",
        {{"command_line", "locomanip-supervisor black box (" + p.trigger + ")"},
         {"stack", context_.stack},
         {"host", host},
         {"pid", std::to_string(::getpid())},
         {"start_monotonic_ns", std::to_string(from_ns)},
         {"start_realtime_ns", std::to_string(p.realtime_ns - (p.trigger_ns - from_ns))},
         {"time_base",
          "log_time = MsgHeader.stamp_ns (CLOCK_MONOTONIC, or simulated time on the lockstep clock); "
          "publish_time = CLOCK_MONOTONIC when the supervisor sampled the message; sequence = "
          "MsgHeader.seq mod 2^32; latest-value channels sampled at the supervisor's rate"}});
    if (!context_.config_content.empty())
      w.AddMetadata("locomanip.config_file",
                    {{"path", context_.config_path}, {"content", context_.config_content}});
    record::StringMap dep{{"clock", context_.clock}, {"stack", context_.stack}};
    for (const auto& [k, v] : context_.variables) dep["var." + k] = v;
    w.AddMetadata("locomanip.deployment", dep);

    record::StringMap bb{{"trigger", p.trigger},
                         {"reason", p.reason},
                         {"trigger_monotonic_ns", std::to_string(p.trigger_ns)},
                         {"trigger_realtime_ns", std::to_string(p.realtime_ns)},
                         {"trigger_stack_clock_ns", std::to_string(p.stack_clock_ns)},
                         {"window_from_monotonic_ns", std::to_string(from_ns)},
                         {"window_to_monotonic_ns", std::to_string(until_ns)},
                         {"seconds", Num(config_.seconds)},
                         {"after_s", Num(config_.after_s)},
                         {"supervisor_rate_hz", Num(context_.supervisor_rate_hz)},
                         {"reserved_bytes", std::to_string(reserved_)}};
    for (const auto& [ch, why] : refused_) bb["not_recorded." + ch] = why;

    // Every kept message of the window, in the order the supervisor read them.
    std::vector<std::tuple<int64_t, std::size_t, std::size_t>> order;  // read time, track, slot
    std::map<const record::MessageLayout*, uint16_t> schemas;
    std::vector<uint16_t> ids(tracks_.size());
    std::vector<uint64_t> kept(tracks_.size(), 0);
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const Track& t = *tracks_[k];
      const uint64_t n = std::min<uint64_t>(t.pushed, t.capacity);
      for (uint64_t i = t.pushed - n; i < t.pushed; ++i) {
        const std::size_t slot = static_cast<std::size_t>(i % t.capacity);
        if (t.read_ns[slot] >= from_ns && t.read_ns[slot] <= until_ns)
          order.emplace_back(t.read_ns[slot], k, slot);
      }
    }
    std::stable_sort(order.begin(), order.end());
    for (const auto& [read, k, slot] : order) ++kept[k];
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const Track& t = *tracks_[k];
      if (kept[k] == 0) continue;
      auto s = schemas.find(t.layout);
      if (s == schemas.end())
        s = schemas
                .emplace(t.layout,
                         w.AddSchema(t.layout->type_name, "jsonschema", record::JsonSchema(*t.layout)))
                .first;
      const bool ring = t.info.kind == ipc::SegmentKind::kRing;
      ids[k] = w.AddChannel(s->second, t.name, "json",
                            {{"type_name", t.info.type_name},
                             {"type_version", std::to_string(t.layout->version)},
                             {"layout_hash", record::LayoutHashText(t.info.layout_hash)},
                             {"message_size", std::to_string(t.info.message_size)},
                             {"kind", ring ? "ring" : "latest"},
                             {"capacity", std::to_string(t.info.capacity)},
                             {"segment", t.info.path}});
      bb[t.name + ".kept"] = std::to_string(kept[k]);
      bb[t.name + ".slots"] = std::to_string(t.capacity);
      bb[t.name + ".evicted_in_window"] = std::to_string(t.evicted_in_window);
    }
    w.AddMetadata("locomanip.black_box", bb);
    std::string json;
    int64_t first = 0, last = 0;
    for (const auto& [read, k, slot] : order) {
      const Track& t = *tracks_[k];
      const char* bytes = t.data.data() + slot * t.info.message_size;
      ipc::MsgHeader h;
      std::memcpy(&h, bytes, sizeof(h));
      json.clear();
      record::EncodeJson(*t.layout, bytes, &json);
      w.WriteMessage(ids[k], static_cast<uint32_t>(h.seq),
                     static_cast<uint64_t>(std::max<int64_t>(h.stamp_ns, 0)), static_cast<uint64_t>(read),
                     json);
      if (d.messages == 0) first = read;
      last = read;
      ++d.messages;
    }
    // The recorder's end-of-file summary, so that `locomanip log info` reports skips and losses the same way.
    record::StringMap summary{{"stop_reason", "black box: " + p.trigger},
                              {"duration_s", Num(static_cast<double>(until_ns - from_ns) / 1e9)},
                              {"messages", std::to_string(d.messages)}};
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const Track& t = *tracks_[k];
      if (kept[k] == 0) continue;
      summary[t.name + ".messages"] = std::to_string(kept[k]);
      summary[t.name + ".lost"] = std::to_string(t.lost_before + t.tap->lost() + t.evicted_in_window);
      summary[t.name + ".skipped"] = std::to_string(t.skipped_before + t.tap->skipped());
    }
    w.AddMetadata("locomanip.recording_summary", summary);
    w.Close();
    d.bytes = w.stats().bytes_written;
    fs::rename(partial, d.path);
    d.channels =
        static_cast<std::size_t>(std::count_if(kept.begin(), kept.end(), [](uint64_t n) { return n > 0; }));
    d.span_s = static_cast<double>(last - first) / 1e9;
    d.ok = true;
  } catch (const std::exception& e) {
    d.error = e.what();
  }
  d.write_s = static_cast<double>(runtime::MonotonicNowNs() - t0) / 1e9;
  return d;
}

void BlackBox::PruneOldFiles() const {
  std::error_code ec;
  std::vector<fs::path> files;
  const std::string prefix = FilePrefix(context_.stack);
  for (const auto& e : fs::directory_iterator(config_.dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0 && n.size() > 5 && n.compare(n.size() - 5, 5, ".mcap") == 0)
      files.push_back(e.path());
  }
  if (files.size() <= static_cast<std::size_t>(config_.keep)) return;
  std::sort(files.begin(), files.end());  // the names sort by time
  for (std::size_t i = 0; i + static_cast<std::size_t>(config_.keep) < files.size(); ++i)
    fs::remove(files[i], ec);
}

}  // namespace locomanip::daemon

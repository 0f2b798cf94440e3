#include "drivers/go2/dds_link.hpp"

#include <array>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "drivers/go2/crc.hpp"
#include "drivers/go2/idl_convert.hpp"

namespace locomanip::go2 {
namespace {

// Per-topic facts: the idlc type, its descriptor and the topic name.
template <class Image>
struct WireTraits;

template <>
struct WireTraits<LowCmdImage> {
  using Idl = IdlLowCmd;
  static const dds_topic_descriptor_t* Descriptor() { return &unitree_go_msg_dds__LowCmd__desc; }
  static constexpr const char* kTopic = kTopicLowCmd;
  static constexpr bool kHasTick = false;
};

template <>
struct WireTraits<LowStateImage> {
  using Idl = IdlLowState;
  static const dds_topic_descriptor_t* Descriptor() { return &unitree_go_msg_dds__LowState__desc; }
  static constexpr const char* kTopic = kTopicLowState;
  static constexpr bool kHasTick = true;
};

[[noreturn]] void ThrowDds(const std::string& what, dds_return_t rc) {
  throw std::runtime_error("go2 dds: " + what + ": " + dds_strretcode(rc) + " (" + std::to_string(rc) + ")");
}

dds_entity_t Check(dds_entity_t e, const std::string& what) {
  if (e < 0) ThrowDds(what, e);
  return e;
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Domains this process created through Go2DdsParticipant, shared by reference count. Setup-time only.
struct DomainEntry {
  dds_entity_t domain = 0;  // 0: created by someone else, not ours to delete
  std::string xml;
  int refs = 0;
};
std::mutex g_domains_mutex;
std::map<uint32_t, DomainEntry>& Domains() {
  static std::map<uint32_t, DomainEntry> domains;
  return domains;
}

dds_qos_t* MakeQos(Reliability reliability, uint32_t depth, dds_duration_t max_blocking, bool writer) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(
      qos, reliability == Reliability::kReliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
      max_blocking);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, static_cast<int32_t>(depth));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  if (writer) {
    // Plain XCDR1 on the wire, what ROS 2 / rmw_cyclonedds and the SDK's Cyclone 0.10.2 default to for @final
    // types (go2.md §1.5). Cyclone already picks XCDR1 for these types; saying so keeps it from changing
    // silently.
    const dds_data_representation_id_t reps[] = {DDS_DATA_REPRESENTATION_XCDR1};
    dds_qset_data_representation(qos, 1, reps);
  } else {
    // Accept either representation from a peer we do not control.
    const dds_data_representation_id_t reps[] = {DDS_DATA_REPRESENTATION_XCDR1,
                                                 DDS_DATA_REPRESENTATION_XCDR2};
    dds_qset_data_representation(qos, 2, reps);
  }
  return qos;
}

struct QosDeleter {
  void operator()(dds_qos_t* q) const { dds_delete_qos(q); }
};

bool PollUntil(std::chrono::milliseconds timeout, auto&& done) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// Participant

std::string BuildCycloneConfigXml(const Go2DdsConfig& config) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\"><General><Interfaces>";
  if (config.network_interface.empty()) {
    x << "<NetworkInterface autodetermine=\"true\" priority=\"default\" multicast=\"default\"/>";
  } else {
    x << "<NetworkInterface name=\"" << XmlEscape(config.network_interface)
      << "\" priority=\"default\" multicast=\"default\"/>";
  }
  x << "</Interfaces>";
  // "lo" cannot multicast; saying so up front spares Cyclone's "disabling multicast" warning. Discovery then
  // runs over unicast to the participant ports on 127.0.0.1, as Cyclone would fall back to anyway.
  if (config.network_interface == "lo") x << "<AllowMulticast>false</AllowMulticast>";
  x << "</General>";
  x << "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>"
    << config.max_auto_participant_index << "</MaxAutoParticipantIndex></Discovery>";
  x << config.extra_xml << "</Domain></CycloneDDS>";
  return x.str();
}

Go2DdsParticipant::Go2DdsParticipant(const Go2DdsConfig& config) : config_(config) {
  const std::string xml = BuildCycloneConfigXml(config);
  const std::string where =
      "domain " + std::to_string(config.domain_id) + " on interface '" + config.network_interface + "'";
  {
    std::lock_guard lock(g_domains_mutex);
    auto it = Domains().find(config.domain_id);
    if (it != Domains().end()) {
      if (it->second.xml != xml)
        throw std::runtime_error(
            "go2 dds: " + where +
            ": this process already created the domain with a different configuration (" + it->second.xml +
            ")");
    } else {
      DomainEntry entry;
      entry.xml = xml;
      const dds_entity_t d = dds_create_domain(config.domain_id, xml.c_str());
      if (d >= 0) {
        entry.domain = d;
      } else if (d != DDS_RETCODE_PRECONDITION_NOT_MET) {
        ThrowDds("dds_create_domain(" + where + ", " + xml + ")", d);
      }
      it = Domains().emplace(config.domain_id, entry).first;
    }
    ++it->second.refs;
    owns_domain_config_ = it->second.domain != 0;
  }
  participant_ = dds_create_participant(config.domain_id, nullptr, nullptr);
  if (participant_ < 0) {
    const dds_return_t rc = participant_;
    participant_ = 0;
    std::lock_guard lock(g_domains_mutex);
    auto it = Domains().find(config.domain_id);
    if (--it->second.refs == 0) {
      if (it->second.domain != 0) dds_delete(it->second.domain);
      Domains().erase(it);
    }
    ThrowDds("dds_create_participant(" + where + ")", rc);
  }
}

Go2DdsParticipant::~Go2DdsParticipant() {
  if (participant_ > 0) dds_delete(participant_);
  std::lock_guard lock(g_domains_mutex);
  auto it = Domains().find(config_.domain_id);
  if (it != Domains().end() && --it->second.refs == 0) {
    if (it->second.domain != 0) dds_delete(it->second.domain);
    Domains().erase(it);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// Writer

template <class Image>
struct Go2Writer<Image>::Impl {
  using Traits = WireTraits<Image>;
  WriterOptions options;
  dds_entity_t topic = 0;
  dds_entity_t writer = 0;
  Image image{};
  typename Traits::Idl idl{};
  uint64_t written = 0;
  uint64_t errors = 0;

  bool Publish(const Image& img) noexcept {
    ToIdl(img, &idl);
    const dds_return_t rc = dds_write(writer, &idl);
    if (rc < 0) {
      ++errors;
      return false;
    }
    ++written;
    return true;
  }
};

template <class Image>
Go2Writer<Image>::Go2Writer(Go2DdsParticipant& participant, const WriterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  using Traits = WireTraits<Image>;
  impl_->options = options;
  const std::string what = std::string("writer of ") + Traits::kTopic + " (domain " +
                           std::to_string(participant.config().domain_id) + ")";
  impl_->topic =
      Check(dds_create_topic(participant.handle(), Traits::Descriptor(), Traits::kTopic, nullptr, nullptr),
            "create topic for " + what);
  std::unique_ptr<dds_qos_t, QosDeleter> qos(MakeQos(
      options.reliability, options.history_depth,
      std::chrono::duration_cast<std::chrono::nanoseconds>(options.max_blocking).count(), /*writer=*/true));
  const dds_entity_t w = dds_create_writer(participant.handle(), impl_->topic, qos.get(), nullptr);
  if (w < 0) {
    dds_delete(impl_->topic);
    ThrowDds("create " + what, w);
  }
  impl_->writer = w;
}

template <class Image>
Go2Writer<Image>::~Go2Writer() {
  dds_delete(impl_->writer);
  dds_delete(impl_->topic);
}

template <class Image>
bool Go2Writer<Image>::Write(const Image& image) noexcept {
  impl_->image = image;
  if (impl_->options.stamp_head) StampHead(&impl_->image, impl_->options.level_flag);
  StampCrc(&impl_->image);
  return impl_->Publish(impl_->image);
}

template <class Image>
bool Go2Writer<Image>::WriteUnchecked(const Image& image) noexcept {
  return impl_->Publish(image);
}

template <class Image>
uint64_t Go2Writer<Image>::written() const noexcept {
  return impl_->written;
}
template <class Image>
uint64_t Go2Writer<Image>::write_errors() const noexcept {
  return impl_->errors;
}
template <class Image>
dds_entity_t Go2Writer<Image>::handle() const noexcept {
  return impl_->writer;
}

template <class Image>
uint32_t Go2Writer<Image>::matched_readers() const noexcept {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(impl_->writer, &st) < 0) return 0;
  return st.current_count;
}

template <class Image>
bool Go2Writer<Image>::WaitForReaders(uint32_t n, std::chrono::milliseconds timeout) const noexcept {
  return PollUntil(timeout, [&] { return matched_readers() >= n; });
}

// ---------------------------------------------------------------------------------------------------------------
// Reader

template <>
ReaderOptions DefaultReaderOptions<LowCmdImage>() {
  return ReaderOptions{};
}

template <>
ReaderOptions DefaultReaderOptions<LowStateImage>() {
  ReaderOptions o;
  o.checks.head_and_level = false;
  return o;
}

template <class Image>
struct Go2Reader<Image>::Impl {
  using Traits = WireTraits<Image>;
  ReaderOptions options;
  dds_entity_t topic = 0;
  dds_entity_t reader = 0;
  dds_entity_t read_condition = 0;
  dds_entity_t guard = 0;
  dds_entity_t waitset = 0;
  // Preallocated take buffers: dds_take deserialises straight into `samples` (non-null pointers, so no loan).
  std::array<typename Traits::Idl, kBatch> samples{};
  std::array<void*, kBatch> pointers{};
  std::array<dds_sample_info_t, kBatch> infos{};
  std::array<Image, kBatch> accepted{};
  WireCounters counters;
  int64_t newest_source_stamp_ns = 0;  // source_timestamp of the newest accepted sample
  bool have_tick = false;
  uint32_t last_tick = 0;
  std::array<dds_instance_handle_t, kMaxTrackedWriters> writers{};  // [0] is the primary writer

  // Counts the writer of one valid sample (WireCounters::writers_seen, from_other_writers).
  void CountWriter(dds_instance_handle_t writer) noexcept {
    const std::size_t seen = static_cast<std::size_t>(counters.writers_seen);
    if (seen > 0 && writer == writers[0]) return;  // the common case: the primary writer
    if (seen > 0) ++counters.from_other_writers;
    for (std::size_t i = 1; i < seen; ++i)
      if (writers[i] == writer) return;
    if (seen < writers.size()) {
      writers[seen] = writer;
      ++counters.writers_seen;
    }
  }

  void Track(const Image& image) noexcept {
    if constexpr (Traits::kHasTick) {
      if (have_tick) {
        const uint32_t d = image.tick - last_tick;  // modulo 2^32: a wrap is not a gap
        const uint32_t step = options.tick_step == 0 ? 1 : options.tick_step;
        if (d == 0 || d > 0x80000000u) {
          ++counters.tick_backwards;
        } else if (d > step) {
          ++counters.tick_gaps;
          counters.ticks_missing += (d + step / 2) / step - 1;
        }
      }
      have_tick = true;
      last_tick = image.tick;
    }
  }

  void Count(FrameStatus status) noexcept {
    switch (status) {
      case FrameStatus::kOk:
        ++counters.accepted;
        break;
      case FrameStatus::kBadCrc:
        ++counters.bad_crc;
        break;
      case FrameStatus::kBadHead:
        ++counters.bad_head;
        break;
      case FrameStatus::kBadLevelFlag:
        ++counters.bad_level_flag;
        break;
      case FrameStatus::kNonFinite:
        ++counters.non_finite;
        break;
    }
  }

  void RefreshStatus() noexcept {
    dds_sample_lost_status_t lost{};
    if (dds_get_sample_lost_status(reader, &lost) >= 0) counters.dds_sample_lost = lost.total_count;
    dds_sample_rejected_status_t rejected{};
    if (dds_get_sample_rejected_status(reader, &rejected) >= 0)
      counters.dds_sample_rejected = rejected.total_count;
  }
};

template <class Image>
Go2Reader<Image>::Go2Reader(Go2DdsParticipant& participant, const ReaderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  using Traits = WireTraits<Image>;
  Impl& m = *impl_;
  m.options = options;
  if (options.history_depth == 0 || options.history_depth > 1024)
    throw std::invalid_argument(std::string("go2 dds: reader of ") + Traits::kTopic +
                                ": history_depth must be 1..1024, got " +
                                std::to_string(options.history_depth));
  for (uint32_t i = 0; i < kBatch; ++i) m.pointers[i] = &m.samples[i];
  const std::string what = std::string("reader of ") + Traits::kTopic + " (domain " +
                           std::to_string(participant.config().domain_id) + ")";
  const dds_entity_t pp = participant.handle();
  try {
    m.topic = Check(dds_create_topic(pp, Traits::Descriptor(), Traits::kTopic, nullptr, nullptr),
                    "create topic for " + what);
    std::unique_ptr<dds_qos_t, QosDeleter> qos(
        MakeQos(options.reliability, options.history_depth, DDS_MSECS(100), /*writer=*/false));
    m.reader = Check(dds_create_reader(pp, m.topic, qos.get(), nullptr), "create " + what);
    m.read_condition = Check(dds_create_readcondition(m.reader, DDS_ANY_STATE), "read condition of " + what);
    m.guard = Check(dds_create_guardcondition(pp), "guard condition of " + what);
    m.waitset = Check(dds_create_waitset(pp), "waitset of " + what);
    dds_return_t rc = dds_waitset_attach(m.waitset, m.read_condition, m.read_condition);
    if (rc < 0) ThrowDds("attach read condition of " + what, rc);
    rc = dds_waitset_attach(m.waitset, m.guard, m.guard);
    if (rc < 0) ThrowDds("attach guard condition of " + what, rc);
  } catch (...) {
    for (dds_entity_t e : {m.waitset, m.guard, m.read_condition, m.reader, m.topic})
      if (e > 0) dds_delete(e);
    throw;
  }
}

template <class Image>
Go2Reader<Image>::~Go2Reader() {
  Impl& m = *impl_;
  dds_delete(m.waitset);
  dds_delete(m.guard);
  dds_delete(m.read_condition);
  dds_delete(m.reader);
  dds_delete(m.topic);
}

template <class Image>
bool Go2Reader<Image>::WaitForData(std::chrono::nanoseconds timeout) noexcept {
  Impl& m = *impl_;
  std::array<dds_attach_t, 2> triggered{};
  const dds_return_t n = dds_waitset_wait(m.waitset, triggered.data(), triggered.size(), timeout.count());
  bool data = false;
  for (dds_return_t i = 0; i < n; ++i) {
    if (triggered[static_cast<size_t>(i)] == static_cast<dds_attach_t>(m.guard)) {
      bool was = false;
      dds_take_guardcondition(m.guard, &was);
      return false;
    }
    if (triggered[static_cast<size_t>(i)] == static_cast<dds_attach_t>(m.read_condition)) data = true;
  }
  return data;
}

template <class Image>
void Go2Reader<Image>::Wake() noexcept {
  dds_set_guardcondition(impl_->guard, true);
}

template <class Image>
std::span<const Image> Go2Reader<Image>::TakeBatch(bool* more) noexcept {
  Impl& m = *impl_;
  const dds_return_t n = dds_take(m.reader, m.pointers.data(), m.infos.data(), kBatch, kBatch);
  if (n < 0) {
    ++m.counters.take_errors;
    *more = false;
    m.RefreshStatus();
    return {};
  }
  *more = static_cast<uint32_t>(n) == kBatch;
  uint32_t k = 0;
  for (dds_return_t i = 0; i < n; ++i) {
    if (!m.infos[static_cast<size_t>(i)].valid_data) continue;  // dispose / unregister notifications
    ++m.counters.taken;
    m.CountWriter(m.infos[static_cast<size_t>(i)].publication_handle);
    Image& image = m.accepted[k];
    FromIdl(m.samples[static_cast<size_t>(i)], &image);
    const FrameStatus status = CheckFrame(image, m.options.checks);
    m.Count(status);
    if (status != FrameStatus::kOk) continue;
    m.Track(image);
    m.newest_source_stamp_ns = m.infos[static_cast<size_t>(i)].source_timestamp;
    ++k;
  }
  if (!*more) m.RefreshStatus();
  return std::span<const Image>(m.accepted.data(), k);
}

template <class Image>
bool Go2Reader<Image>::TakeLatest(Image* out) noexcept {
  bool got = false;
  bool more = true;
  while (more) {
    const std::span<const Image> batch = TakeBatch(&more);
    if (batch.empty()) continue;
    impl_->counters.superseded += batch.size() - 1 + (got ? 1 : 0);
    *out = batch.back();
    got = true;
  }
  return got;
}

template <class Image>
const WireCounters& Go2Reader<Image>::counters() const noexcept {
  return impl_->counters;
}
template <class Image>
int64_t Go2Reader<Image>::newest_source_stamp_ns() const noexcept {
  return impl_->newest_source_stamp_ns;
}
template <class Image>
dds_entity_t Go2Reader<Image>::handle() const noexcept {
  return impl_->reader;
}

template <class Image>
uint32_t Go2Reader<Image>::matched_writers() const noexcept {
  dds_subscription_matched_status_t st{};
  if (dds_get_subscription_matched_status(impl_->reader, &st) < 0) return 0;
  return st.current_count;
}

template <class Image>
bool Go2Reader<Image>::WaitForWriters(uint32_t n, std::chrono::milliseconds timeout) const noexcept {
  return PollUntil(timeout, [&] { return matched_writers() >= n; });
}

template class Go2Writer<LowCmdImage>;
template class Go2Writer<LowStateImage>;
template class Go2Reader<LowCmdImage>;
template class Go2Reader<LowStateImage>;

}  // namespace locomanip::go2

// The DDS link of the Go2 wire layer: a participant configured by domain id and network interface, typed
// writers that seal frames (head, level_flag, CRC) and typed readers that take every sample, check it and
// count what they drop. Used by both ends of the link:
//
//   Go2 driver process:  LowStateReader on rt/lowstate,  LowCmdWriter on rt/lowcmd   (domain 0 robot / 1 sim)
//   simulator:           LowCmdReader  on rt/lowcmd,     LowStateWriter on rt/lowstate
//
// Wire compatibility: the types are idl/unitree_go.idl (type hashes identical to Unitree SDK2's), serialised
// by Cyclone DDS 0.10.2 as plain XCDR1 little endian (encapsulation 00 01), 808 payload bytes per LowCmd_ and
// 1176 per LowState_.
//
// QoS (README.md "QoS" has the measurements): writers RELIABLE, readers BEST_EFFORT by default, KEEP_LAST
// history, VOLATILE. Reliable-writer / best-effort-reader is what matches any peer whatever it requests (a
// reliable writer satisfies both kinds of reader; a best-effort reader accepts both kinds of writer), and the
// SDK's own QoS is not visible in its headers (go2.md §1.10). A control stream wants the newest sample, not a
// retransmission of an old one, so the reader side stays best-effort; losses show up as tick gaps.
//
// Threads: each Go2Writer / Go2Reader is used by one thread at a time (the RT loop), except
// Go2Reader::Wake(), which any thread may call. Setup (constructors) throws std::runtime_error naming the
// entity, domain and the Cyclone return code; the hot path (Write, WaitForData, Take*) is noexcept and does
// not allocate on our side (README.md "Allocation" for what Cyclone does underneath).
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include "drivers/go2/frame.hpp"
#include "drivers/go2/image.hpp"

namespace locomanip::go2 {

// ---------------------------------------------------------------------------------------------------------------
// Participant

struct Go2DdsConfig {
  // 0 on the real robot, 1 for unitree_mujoco and our simulator (go2.md §1.10).
  uint32_t domain_id = kSimulatorDomainId;
  // Network interface wired to the robot ("enp3s0", "eth0"), or "lo" for a simulator on this machine. Empty
  // lets Cyclone choose (autodetermine), which on a multi-homed machine may be the wrong NIC.
  std::string network_interface = "lo";
  // Cyclone probes this many participant indices for unicast discovery (lo has no multicast). Raise it when
  // more participants share the machine than the default 9 allows.
  uint32_t max_auto_participant_index = 60;
  // Extra XML placed inside <Domain> (tracing, socket buffer sizes, ...), already well formed.
  std::string extra_xml;

  static Go2DdsConfig Simulator() { return Go2DdsConfig{}; }
  static Go2DdsConfig Robot(std::string interface_name) {
    Go2DdsConfig c;
    c.domain_id = kRobotDomainId;
    c.network_interface = std::move(interface_name);
    return c;
  }
};

// The Cyclone XML configuration for `config`: <CycloneDDS><Domain id="any"><General><Interfaces>
// <NetworkInterface name=... priority="default" multicast="default"/> ..., as the Python SDK builds it.
std::string BuildCycloneConfigXml(const Go2DdsConfig& config);

// A DomainParticipant on config.domain_id, with the domain created from BuildCycloneConfigXml(config)
// (through dds_create_domain, so CYCLONEDDS_URI does not apply to this domain). Several participants of one
// process may share a domain if they ask for the same configuration; asking for a different one throws,
// because Cyclone would silently keep the first. If something else in the process already created the domain
// (e.g. a plain dds_create_participant), that configuration is used and owns_domain_config() is false.
class Go2DdsParticipant {
 public:
  explicit Go2DdsParticipant(const Go2DdsConfig& config);
  ~Go2DdsParticipant();
  Go2DdsParticipant(const Go2DdsParticipant&) = delete;
  Go2DdsParticipant& operator=(const Go2DdsParticipant&) = delete;

  dds_entity_t handle() const noexcept { return participant_; }
  const Go2DdsConfig& config() const noexcept { return config_; }
  bool owns_domain_config() const noexcept { return owns_domain_config_; }

 private:
  Go2DdsConfig config_;
  dds_entity_t participant_ = 0;
  bool owns_domain_config_ = false;
};

// ---------------------------------------------------------------------------------------------------------------
// Writers

enum class Reliability : uint8_t { kBestEffort, kReliable };

struct WriterOptions {
  Reliability reliability = Reliability::kReliable;
  uint32_t history_depth = 2;  // KEEP_LAST; only matters for retransmissions to reliable readers
  // Reliable writes block at most this long when a reliable reader is behind (then the write fails and counts
  // in write_errors()); with KEEP_LAST history Cyclone normally never blocks.
  std::chrono::microseconds max_blocking{1000};
  bool stamp_head = true;  // Write() sets head = FE EF and level_flag
  uint8_t level_flag = kLevelLow;
};

// A writer of one Go2 topic: Go2Writer<LowCmdImage> on rt/lowcmd, Go2Writer<LowStateImage> on rt/lowstate.
template <class Image>
class Go2Writer {
 public:
  explicit Go2Writer(Go2DdsParticipant& participant, const WriterOptions& options = {});
  ~Go2Writer();
  Go2Writer(const Go2Writer&) = delete;
  Go2Writer& operator=(const Go2Writer&) = delete;

  // Seals a copy of `image` (head and level_flag per options, padding zeroed, crc) and publishes it.
  // Returns false if Cyclone refused the write (counted in write_errors()).
  bool Write(const Image& image) noexcept;
  // Publishes `image` exactly as given (head, level_flag and crc untouched): fault injection and replay only.
  bool WriteUnchecked(const Image& image) noexcept;

  uint64_t written() const noexcept;
  uint64_t write_errors() const noexcept;

  // Setup and diagnostics (not RT): readers currently matched, and a bounded wait for at least `n` of them.
  uint32_t matched_readers() const noexcept;
  bool WaitForReaders(uint32_t n, std::chrono::milliseconds timeout) const noexcept;
  dds_entity_t handle() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// ---------------------------------------------------------------------------------------------------------------
// Readers

// What a reader saw, cumulative since construction. Every valid-data sample taken from DDS lands in exactly
// one of accepted / bad_crc / bad_head / bad_level_flag / non_finite.
struct WireCounters {
  uint64_t taken = 0;           // valid-data samples taken from the DDS reader cache
  uint64_t accepted = 0;        // passed CheckFrame() and were handed to the caller
  uint64_t bad_crc = 0;         // dropped: crc field != ComputeCrc(image)
  uint64_t bad_head = 0;        // dropped: head != FE EF (when checked)
  uint64_t bad_level_flag = 0;  // dropped: level_flag != expected (when checked)
  uint64_t non_finite = 0;      // dropped: NaN or Inf in a float field
  // LowState only (LowCmd_ has no sequence field): the tick of consecutive accepted samples.
  uint64_t tick_gaps = 0;       // times the tick advanced by more than tick_step
  uint64_t ticks_missing = 0;   // sum over gaps of the samples that should have been there
  uint64_t tick_backwards = 0;  // tick repeated or went back (publisher restart, duplicate)
  // DDS-level status of the reader (refreshed on every take call).
  uint64_t dds_sample_lost = 0;  // SAMPLE_LOST total_count (e.g. a gap Cyclone detected in a reliable stream)
  uint64_t dds_sample_rejected = 0;  // SAMPLE_REJECTED total_count (resource limits)
  uint64_t take_errors = 0;          // dds_take returned an error
  uint64_t superseded = 0;  // TakeLatest(): accepted samples overtaken by a newer one in the same call
  // The writers of the valid-data samples, told apart by the sample info's publication_handle: on rt/lowcmd
  // every writer commands the legs, and only one should exist (foreign_writer_watch.hpp). Distinct writers
  // are tracked up to kMaxTrackedWriters (writers_seen stops there); a restarted peer is a new writer.
  uint64_t writers_seen = 0;
  uint64_t from_other_writers = 0;  // samples whose writer is not the first one seen (primary)
};
inline constexpr uint32_t kMaxTrackedWriters = 16;

struct ReaderOptions {
  Reliability reliability = Reliability::kBestEffort;
  // KEEP_LAST depth of the reader cache: samples that arrive between two takes. 8 covers 16 ms of a 500 Hz
  // stream or 8 ms at 1 kHz; older ones are overwritten (and show as tick gaps).
  uint32_t history_depth = 8;
  FrameChecks checks;
  uint32_t tick_step = 1;  // expected tick increment between consecutive LowState samples (TickStepForRate)
};

// LowState's tick counts milliseconds (go2.md §2: tick = round(sim time / 1 ms) in unitree_mujoco), so a stream
// at `rate_hz` advances it by 1000 / rate_hz per sample: 1 at 1 kHz, 2 at 500 Hz. A rate that does not divide
// 1000 alternates between two steps; the larger one is the expected step, so neither counts as a gap.
constexpr uint32_t TickStepForRate(double rate_hz) noexcept {
  if (!(rate_hz > 0.0) || rate_hz >= 1000.0) return 1;
  const double ms = 1000.0 / rate_hz;
  const auto whole = static_cast<uint32_t>(ms);
  return static_cast<double>(whole) < ms - 1e-9 ? whole + 1 : whole;
}

// Defaults per topic. LowCmd: every check. LowState: the CRC and finiteness only, because which head and
// level_flag the real robot puts in LowState_ is not in go2.md's sources; turn head_and_level on for our own
// simulator, which stamps FE EF / 0xFF.
template <class Image>
ReaderOptions DefaultReaderOptions();

// A reader of one Go2 topic. Samples are taken from the reader cache (never read-and-left), each converted to
// an image, checked with CheckFrame() and either handed to the caller or counted and dropped. Use
// WaitForData() to block on the waitset until something arrives, then TakeEach()/TakeLatest() to drain the
// whole cache.
template <class Image>
class Go2Reader {
 public:
  static constexpr uint32_t kBatch = 16;  // samples per dds_take; TakeEach loops until the cache is empty

  explicit Go2Reader(Go2DdsParticipant& participant,
                     const ReaderOptions& options = DefaultReaderOptions<Image>());
  ~Go2Reader();
  Go2Reader(const Go2Reader&) = delete;
  Go2Reader& operator=(const Go2Reader&) = delete;

  // Blocks on the waitset until samples are waiting (true), the timeout expires or Wake() is called (false).
  bool WaitForData(std::chrono::nanoseconds timeout) noexcept;
  // Makes a WaitForData() in another thread return false now (shutdown). Safe from any thread.
  void Wake() noexcept;

  // Takes every waiting sample in arrival order and calls on_sample(const Image&) for each accepted one.
  // Returns the number of accepted samples. on_sample must not throw.
  template <class F>
  uint32_t TakeEach(F&& on_sample) noexcept {
    uint32_t n = 0;
    bool more = true;
    while (more) {
      for (const Image& image : TakeBatch(&more)) {
        on_sample(image);
        ++n;
      }
    }
    return n;
  }
  // Takes every waiting sample; if at least one was accepted, copies the newest to *out and returns true.
  bool TakeLatest(Image* out) noexcept;

  const WireCounters& counters() const noexcept;
  // The writer's source timestamp (DDS, CLOCK_REALTIME ns) of the newest accepted sample; 0 before the first.
  // Comparable with this host's CLOCK_REALTIME only when the writer shares the host's clock (the simulator).
  int64_t newest_source_stamp_ns() const noexcept;

  // Setup and diagnostics (not RT).
  uint32_t matched_writers() const noexcept;
  bool WaitForWriters(uint32_t n, std::chrono::milliseconds timeout) const noexcept;
  dds_entity_t handle() const noexcept;

 private:
  // One dds_take of up to kBatch samples; returns the accepted ones (valid until the next call) and sets
  // *more when the batch was full, i.e. the cache may hold more.
  std::span<const Image> TakeBatch(bool* more) noexcept;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using LowCmdWriter = Go2Writer<LowCmdImage>;
using LowStateWriter = Go2Writer<LowStateImage>;
using LowCmdReader = Go2Reader<LowCmdImage>;
using LowStateReader = Go2Reader<LowStateImage>;

}  // namespace locomanip::go2

// A one-way link for the robot's state (LowState over Ethernet, the arm's CAN feedback): each sample offered
// at time t is lost with probability p, independently, or arrives at
//     release = max(t + delay + U(0, jitter), release of the previous sample)
// so jitter never reorders samples (Ethernet on one cable and one DDS writer, or one CAN bus, deliver in
// order). The release time goes with the sample into a DelayLine (delay_line.hpp); the bridges publish what
// is due.
//
// RT class: construction setup; Offer noexcept, allocation-free.
#pragma once

#include <cstdint>

#include "config/world/world_spec.hpp"
#include "tools/sim/world/world_rng.hpp"

namespace locomanip::sim::world {

struct LinkCounters {
  uint64_t offered = 0;
  uint64_t lost = 0;
  uint64_t overflows = 0;  // the bridge's delay line was full (counted by the bridge through CountOverflow)
  uint64_t cut = 0;        // not sent during the spec's outage (counted by the bridge through CountCut)
};

class LinkModel {
 public:
  LinkModel(const config::LinkSpec& spec, uint64_t seed, Salt salt) noexcept;

  // A sample sent at now_ns: false if lost, else true and *release_ns = its arrival time.
  bool Offer(int64_t now_ns, int64_t* release_ns) noexcept;
  void CountOverflow() noexcept { ++counters_.overflows; }
  void CountCut() noexcept { ++counters_.cut; }

  bool enabled() const noexcept { return spec_.enabled(); }
  const config::LinkSpec& spec() const noexcept { return spec_; }
  const LinkCounters& counters() const noexcept { return counters_; }

 private:
  config::LinkSpec spec_;
  WorldRng rng_;
  int64_t delay_ns_ = 0;
  double jitter_ns_ = 0;
  int64_t last_release_ns_ = INT64_MIN;
  LinkCounters counters_;
};

}  // namespace locomanip::sim::world

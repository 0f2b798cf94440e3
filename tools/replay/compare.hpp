// Field-by-field comparison of replayed outputs with recorded ones (`locomanip replay --compare`).
//
// Messages are paired by header.stamp_ns: exactly on the lockstep clock (the replay runs the controllers at the
// recorded instants); for a wall-clock recording each recorded message with the nearest replayed one within half
// the larger median interval of the two. For every numeric leaf of the field table (arrays element by element, nested structs by
// "a.b") it keeps max |new - recorded| and the RMS over the pairs; a pair counts as identical only when the bytes
// are (NaN with the same bits included). Text fields count as one difference when their bytes differ. Ignored
// fields (the writer's pid, wall-clock solve times) are listed in the report.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "record/message_layout.hpp"
#include "tools/replay/recording.hpp"

namespace locomanip::replay {

struct FieldDiff {
  std::string field;      // "tau[3]", "header.seq", "x[2][7]"
  double max_abs = 0;     // max |new - recorded| (inf: one side NaN or text differs)
  double rms = 0;         // over the paired messages
  uint64_t differing = 0; // pairs whose bytes differ
  uint64_t beyond = 0;    // pairs differing by more than the field's tolerance
  double tolerance = 0;   // the field's tolerance
};

struct ChannelComparison {
  std::string channel;
  uint64_t recorded = 0;    // recorded messages inside the replayed window
  uint64_t replayed = 0;
  uint64_t paired = 0;
  uint64_t identical = 0;   // pairs equal byte for byte on every compared field
  int64_t first_difference_ns = -1;  // stamp of the earliest recorded message of a differing pair, -1 if none
  std::string first_difference_field;
  std::vector<FieldDiff> fields;  // every field with a difference, worst (largest max_abs) first
  std::vector<std::string> ignored;
  bool ok = false;          // every message paired and every field within tolerance
  std::string verdict;      // one line: what failed first
};

struct CompareOptions {
  double tolerance = 0;  // absolute, per field; 0: bit-identical
  // "channel:field=X" or "field=X": another absolute tolerance for the fields with that path prefix (the longest
  // matching prefix wins), e.g. torques in N·m beside joint angles in rad.
  std::vector<std::string> field_tolerances;
  // Fraction of the paired messages of a channel allowed beyond the tolerance (0: none). For wall-clock
  // recordings: a discrete decision (the mode seen at arming) may fall a cycle or a few differently.
  double outliers = 0;
  bool exact_stamps = true;  // pair by equal stamps (lockstep); false: nearest stamp (wall)
  std::vector<std::string> ignore;  // "channel:field" or "field" (any channel); prefix match on the field path
};

// The numeric/text leaves of a layout: path, byte offset, kind, element size.
struct Leaf {
  std::string path;
  uint32_t offset;
  record::FieldKind kind;
  uint32_t size;  // bytes (a text field: the whole array)
};
std::vector<Leaf> Leaves(const record::MessageLayout& layout);

// Compares `replayed` with the recorded messages whose stamps lie in [from_ns, to_ns].
ChannelComparison Compare(const std::string& channel, const record::MessageLayout& layout,
                          const std::vector<RecordedMessage>& recorded, const std::vector<RecordedMessage>& replayed,
                          int64_t from_ns, int64_t to_ns, const CompareOptions& options);

// Human-readable report of the comparisons (a few worst fields per channel).
std::string CompareReport(const std::vector<ChannelComparison>& results, double tolerance, int fields_per_channel = 5);

}  // namespace locomanip::replay

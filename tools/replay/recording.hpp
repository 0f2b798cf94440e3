// A recording (tools/record, MCAP + JSON) loaded for replay: every message of every latest-value channel decoded
// back to its exact shared-memory bytes (message_codec.hpp DecodeJson), per channel in file order, plus what the
// recorder stored about the deployment (config file, clock, variables) and which process wrote each channel.
//
// Refuses (throws ReplayError with the reader's own words) a file that is not MCAP, a damaged file (unless
// allow_damaged: then the readable part is used and the damage listed in warnings), a channel whose type this
// build does not know or knows with another layout hash.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "record/message_layout.hpp"

namespace locomanip::replay {

class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RecordedMessage {
  int64_t stamp_ns = 0;  // MsgHeader.stamp_ns (= the MCAP log_time)
  uint64_t seq = 0;      // MsgHeader.seq
  uint32_t writer_id = 0;
  std::string bytes;     // exactly layout->size bytes
};

struct RecordedChannel {
  std::string name;
  std::string kind;  // "latest" | "ring"
  const record::MessageLayout* layout = nullptr;
  std::string writer;  // process name (from the health records' pids), empty if unknown
  std::vector<RecordedMessage> messages;
};

struct Recording {
  std::string path;
  std::string config_path;     // locomanip.config_file path, empty if none stored
  std::string config_content;  // its content
  std::map<std::string, std::string> deployment;  // locomanip.deployment: clock, stack, var.<name>
  std::map<std::string, RecordedChannel> channels;
  std::vector<std::string> warnings;
  bool lockstep() const;  // deployment clock, or guessed from the stamps (simulated time starts at 0)
  std::map<std::string, std::string> variables() const;  // var.<name> entries without the prefix
};

struct LoadOptions {
  bool allow_damaged = false;
  bool rings = false;  // also decode ring channels (logs); replay only injects latest-value channels
};

Recording LoadRecording(const std::string& path, const LoadOptions& options = {});

}  // namespace locomanip::replay

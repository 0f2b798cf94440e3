// locomanip-log (`locomanip log`): inspects MCAP recordings.
//   info FILE [--json]                    channels, counts, rates, span per clock, gaps, CRC errors, damage
//   export FILE --channel NAME --csv OUT  one channel's messages as CSV (one column per leaf field)
// Exit status: 0 file intact, 1 file damaged (everything readable was still reported/exported), 2 usage error
// or not an MCAP file.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "record/json.hpp"
#include "record/mcap_reader.hpp"
#include "record/message_codec.hpp"

namespace {

using namespace locomanip;
using record::McapReader;

struct ChannelStats {
  uint64_t messages = 0;
  uint64_t bytes = 0;
  uint64_t first_time = 0, last_time = 0;
  uint64_t first_seq = 0, last_seq = 0;
  uint64_t gaps = 0;       // sequence jumps (seq > previous + 1)
  uint64_t missing = 0;    // sequence numbers jumped over
  uint64_t reordered = 0;  // seq <= previous
  // The smallest |publish_time - log_time| of its messages: ~0 for a channel stamped on CLOCK_MONOTONIC (the
  // recorder reads each message within a poll of its publication), the machine's uptime at the start of the
  // run for one stamped in simulated time (lockstep runs; sim.truth even on the wall clock).
  uint64_t min_read_offset = UINT64_MAX;
  uint64_t first_stamped = UINT64_MAX;  // the earliest log_time > 0 (0: a message its writer never stamped)
};

// Channels stamped on one clock, and the span of their log times.
struct TimeBase {
  bool monotonic = false;
  uint64_t start = 0, end = 0, messages = 0;
  std::vector<std::string> channels;
};

// A recording mixes time bases: on the lockstep clock the stack's channels are stamped in simulated time but
// the supervisor (always on the wall clock) stamps its own on CLOCK_MONOTONIC, so one span over every
// log_time means nothing. A channel is on CLOCK_MONOTONIC when some message was read within this long of its
// stamp; a simulated stamp is off by the machine's uptime at the start of the run (only a run started within
// a second of boot could be taken for monotonic).
constexpr uint64_t kMonotonicReadOffsetNs = 1'000'000'000;

std::string Get(const record::StringMap& m, const std::string& k) {
  auto it = m.find(k);
  return it == m.end() ? std::string() : it->second;
}

// What one pass over the messages tells: per-channel counts, times, sequence gaps.
struct Scan {
  std::map<uint16_t, ChannelStats> stats;
  uint64_t total = 0;
};

Scan ScanMessages(McapReader& r) {
  Scan scan;
  r.ReadAll([&scan](const record::MessageView& m) {
    ChannelStats& s = scan.stats[m.channel_id];
    if (s.messages == 0) {
      s.first_time = s.last_time = m.log_time;
      s.first_seq = m.sequence;
    } else {
      s.first_time = std::min(s.first_time, m.log_time);
      s.last_time = std::max(s.last_time, m.log_time);
      if (m.sequence > s.last_seq + 1) {
        ++s.gaps;
        s.missing += m.sequence - s.last_seq - 1;
      } else if (m.sequence <= s.last_seq) {
        ++s.reordered;
      }
    }
    s.last_seq = m.sequence;
    s.min_read_offset =
        std::min(s.min_read_offset,
                 m.publish_time > m.log_time ? m.publish_time - m.log_time : m.log_time - m.publish_time);
    if (m.log_time > 0) s.first_stamped = std::min(s.first_stamped, m.log_time);
    ++s.messages;
    s.bytes += m.data.size();
    ++scan.total;
  });
  return scan;
}

// Time bases, the one with the most messages (the stack's clock) first.
std::vector<TimeBase> TimeBases(const McapReader& r, const Scan& scan) {
  std::vector<TimeBase> bases(2);
  bases[1].monotonic = true;
  for (const auto& [id, s] : scan.stats) {
    if (s.messages == 0) continue;
    const bool monotonic = s.min_read_offset <= kMonotonicReadOffsetNs;
    TimeBase& b = bases[monotonic ? 1 : 0];
    // Simulated time starts at 0; on CLOCK_MONOTONIC a 0 is a message its writer never stamped.
    const uint64_t first = monotonic && s.first_stamped != UINT64_MAX ? s.first_stamped : s.first_time;
    b.start = b.messages == 0 ? first : std::min(b.start, first);
    b.end = b.messages == 0 ? s.last_time : std::max(b.end, s.last_time);
    b.messages += s.messages;
    auto ch = r.channels().find(id);
    b.channels.push_back(ch == r.channels().end() ? std::to_string(id) : ch->second.topic);
  }
  std::erase_if(bases, [](const TimeBase& b) { return b.messages == 0; });
  std::stable_sort(bases.begin(), bases.end(),
                   [](const TimeBase& a, const TimeBase& b) { return a.messages > b.messages; });
  return bases;
}

double Rate(const ChannelStats& s) {
  return s.messages > 1 && s.last_time > s.first_time
             ? static_cast<double>(s.messages - 1) / (static_cast<double>(s.last_time - s.first_time) / 1e9)
             : 0.0;
}

ChannelStats StatsOf(const Scan& scan, uint16_t id) {
  const auto it = scan.stats.find(id);
  return it == scan.stats.end() ? ChannelStats{} : it->second;
}

// Everything `info` reports, gathered once for the text and the JSON form.
struct InfoReport {
  std::string file;
  const McapReader* reader = nullptr;
  Scan scan;
  std::vector<TimeBase> bases;
  std::set<std::string> compressions;
  const record::Metadata* summary = nullptr;  // locomanip.recording_summary, if recorded
  uint64_t start_ns = 0, end_ns = 0;          // of the first time base
};

InfoReport Gather(const std::string& file, McapReader& r) {
  InfoReport info;
  info.file = file;
  info.reader = &r;
  info.scan = ScanMessages(r);
  info.bases = TimeBases(r, info.scan);
  if (!info.bases.empty()) {
    info.start_ns = info.bases[0].start;
    info.end_ns = info.bases[0].end;
  }
  for (const auto& c : r.chunks()) info.compressions.insert(c.compression.empty() ? "none" : c.compression);
  for (const auto& md : r.metadata())
    if (md.name == "locomanip.recording_summary") info.summary = &md;
  return info;
}

record::Json ChannelJson(const InfoReport& info, uint16_t id, const record::Channel& ch) {
  const McapReader& r = *info.reader;
  const ChannelStats s = StatsOf(info.scan, id);
  const auto sc = r.schemas().find(ch.schema_id);
  record::Json j = {{"id", id},
                    {"topic", ch.topic},
                    {"schema", sc == r.schemas().end() ? std::string() : sc->second.name},
                    {"message_encoding", ch.message_encoding},
                    {"kind", Get(ch.metadata, "kind")},
                    {"layout_hash", Get(ch.metadata, "layout_hash")},
                    {"messages", s.messages},
                    {"bytes", s.bytes},
                    {"first_seq", s.first_seq},
                    {"last_seq", s.last_seq},
                    {"start_ns", s.first_time},
                    {"end_ns", s.last_time},
                    {"rate_hz", record::JsonNumber(Rate(s))},
                    {"gaps", s.gaps},
                    {"missing", s.missing},
                    {"reordered", s.reordered}};
  if (info.summary) {
    // A count the recorder wrote; anything else there is not a count and is left out.
    const std::string lost = Get(info.summary->metadata, ch.topic + ".lost");
    uint64_t n = 0;
    const auto [end, ec] = std::from_chars(lost.data(), lost.data() + lost.size(), n);
    if (!lost.empty() && ec == std::errc() && end == lost.data() + lost.size()) j["lost_while_recording"] = n;
  }
  if (r.statistics()) {
    const auto it = r.statistics()->channel_message_counts.find(id);
    j["statistics_messages"] = it == r.statistics()->channel_message_counts.end() ? uint64_t{0} : it->second;
  }
  return j;
}

std::string InfoJson(const InfoReport& info) {
  const McapReader& r = *info.reader;
  record::Json j = {
      {"file", info.file},
      {"mcap", true},
      {"size_bytes", r.file_size()},
      {"library", r.header().library},
      {"profile", r.header().profile},
      {"intact", r.intact()},
      {"summary_used", r.summary_used()},
      {"summary_problem", r.summary_problem()},
      {"messages", info.scan.total},
      {"chunks", static_cast<uint64_t>(r.chunks().size())},
      {"compression", info.compressions},
      {"start_ns", info.start_ns},
      {"end_ns", info.end_ns},
      {"duration_s", record::JsonNumber(static_cast<double>(info.end_ns - info.start_ns) / 1e9)},
      {"crc_errors", r.crc_errors()},
      {"errors", r.errors()}};
  record::Json channels = record::Json::array();
  for (const auto& [id, ch] : r.channels()) channels.push_back(ChannelJson(info, id, ch));
  j["channels"] = std::move(channels);
  record::Json metadata = record::Json::array();
  for (const auto& md : r.metadata()) {
    record::Json values = record::Json::object();
    for (const auto& [k, v] : md.metadata)
      values[k] = k == "content" ? std::to_string(v.size()) + " bytes" : v;
    metadata.push_back({{"name", md.name}, {"values", std::move(values)}});
  }
  j["metadata"] = std::move(metadata);
  // Last, so that the channel list comes first in the text (tools search it for a topic).
  record::Json bases = record::Json::array();
  for (const auto& b : info.bases)
    bases.push_back({{"clock", b.monotonic ? "monotonic" : "simulated"},
                     {"start_ns", b.start},
                     {"end_ns", b.end},
                     {"duration_s", record::JsonNumber(static_cast<double>(b.end - b.start) / 1e9)},
                     {"messages", b.messages},
                     {"channels", b.channels}});
  j["time_bases"] = std::move(bases);
  return record::DumpJson(j);
}

// The text form: where the file comes from, its size and spans.
void PrintInfoHeader(const InfoReport& info) {
  const McapReader& r = *info.reader;
  std::printf("file      %s (%llu bytes)\n", info.file.c_str(),
              static_cast<unsigned long long>(r.file_size()));
  std::printf("writer    %s\n", r.header().library.c_str());
  for (const auto& md : r.metadata()) {
    if (md.name == "locomanip.build")
      std::printf("build     locomanip %s (git %s)\n", Get(md.metadata, "version").c_str(),
                  Get(md.metadata, "git_revision").c_str());
    if (md.name == "locomanip.recording")
      std::printf("recorded  stack '%s': %s\n", Get(md.metadata, "stack").c_str(),
                  Get(md.metadata, "command_line").c_str());
    if (md.name == "locomanip.config_file")
      std::printf("config    %s (%zu bytes stored)\n", Get(md.metadata, "path").c_str(),
                  Get(md.metadata, "content").size());
    if (md.name == "locomanip.black_box")  // the supervisor's black box (daemon/supervisor/black_box.hpp)
      std::printf("black box %s: %s (last %s s before it, %s s after)\n", Get(md.metadata, "trigger").c_str(),
                  Get(md.metadata, "reason").c_str(), Get(md.metadata, "seconds").c_str(),
                  Get(md.metadata, "after_s").c_str());
  }
  std::string comp;
  for (const auto& c : info.compressions) comp += (comp.empty() ? "" : ", ") + c;
  std::printf("messages  %llu in %zu chunks (%s)\n", static_cast<unsigned long long>(info.scan.total),
              r.chunks().size(), comp.empty() ? "-" : comp.c_str());
  for (const auto& b : info.bases) {
    std::string names;
    for (const auto& c : b.channels) names += (names.empty() ? "" : ", ") + c;
    if (b.channels.size() > 4) names = std::to_string(b.channels.size()) + " channels";
    std::printf("span      %.3f s of %s from %.3f s to %.3f s (%s)\n",
                static_cast<double>(b.end - b.start) / 1e9,
                b.monotonic ? "CLOCK_MONOTONIC" : "simulated time", static_cast<double>(b.start) / 1e9,
                static_cast<double>(b.end) / 1e9, names.c_str());
  }
  std::printf("index     %s\n",
              r.summary_used() ? "summary used" : ("linear scan: " + r.summary_problem()).c_str());
}

// The text form: one row per channel, then the damage.
void PrintInfoChannels(const InfoReport& info) {
  const McapReader& r = *info.reader;
  std::printf("\n%-24s %-28s %-6s %10s %9s %12s %12s %6s %8s\n", "channel", "schema", "kind", "messages",
              "rate_hz", "first_seq", "last_seq", "gaps", "missing");
  for (const auto& [id, ch] : r.channels()) {
    const ChannelStats s = StatsOf(info.scan, id);
    auto sc = r.schemas().find(ch.schema_id);
    std::printf("%-24s %-28s %-6s %10llu %9.1f %12llu %12llu %6llu %8llu\n", ch.topic.c_str(),
                sc == r.schemas().end() ? "-" : sc->second.name.c_str(), Get(ch.metadata, "kind").c_str(),
                static_cast<unsigned long long>(s.messages), Rate(s),
                static_cast<unsigned long long>(s.first_seq), static_cast<unsigned long long>(s.last_seq),
                static_cast<unsigned long long>(s.gaps), static_cast<unsigned long long>(s.missing));
  }
  if (r.errors().empty()) {
    std::printf("\nintact: all CRCs verified\n");
  } else {
    std::printf("\nDAMAGED (%llu CRC errors):\n", static_cast<unsigned long long>(r.crc_errors()));
    for (const auto& e : r.errors()) std::printf("  - %s\n", e.c_str());
  }
}

int Info(const std::string& file, bool json) {
  std::optional<McapReader> reader;
  try {
    reader.emplace(file);
  } catch (const record::McapError& e) {
    if (json)
      std::printf(
          "%s\n",
          record::DumpJson({{"file", file}, {"mcap", false}, {"error", std::string(e.what())}}).c_str());
    std::fprintf(stderr, "locomanip log: %s\n", e.what());
    return 2;
  }
  const InfoReport info = Gather(file, *reader);
  if (json) {
    std::printf("%s\n", InfoJson(info).c_str());
  } else {
    PrintInfoHeader(info);
    PrintInfoChannels(info);
  }
  return reader->intact() ? 0 : 1;
}

std::string CsvField(const std::string& v) {
  if (v.find_first_of(",\"\n\r") == std::string::npos) return v;
  std::string s = "\"";
  for (char c : v) s += c == '"' ? std::string("\"\"") : std::string(1, c);
  return s + "\"";
}

int Export(const std::string& file, const std::string& channel, const std::string& csv_path) {
  std::optional<McapReader> reader;
  try {
    reader.emplace(file);
  } catch (const record::McapError& e) {
    std::fprintf(stderr, "locomanip log: %s\n", e.what());
    return 2;
  }
  McapReader& r = *reader;
  std::FILE* out = csv_path == "-" ? stdout : std::fopen(csv_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "locomanip log: cannot create %s\n", csv_path.c_str());
    return 2;
  }
  std::vector<std::string> columns;
  std::map<std::string, std::size_t> column_index;
  uint64_t rows = 0, bad = 0;
  bool found_channel = false;
  std::string first_error;
  std::vector<std::string> row;
  std::vector<std::pair<std::string, std::string>> flat;
  r.ReadAll([&](const record::MessageView& m) {
    auto ch = r.channels().find(m.channel_id);
    if (ch == r.channels().end() || ch->second.topic != channel) return;
    found_channel = true;
    record::Json v;
    std::string error;
    if (ch->second.message_encoding != "json" || !record::ParseJson(m.data, &v, &error)) {
      if (first_error.empty())
        first_error =
            ch->second.message_encoding != "json"
                ? "channel " + channel + " is encoded as '" + ch->second.message_encoding + "', not json"
                : "message " + std::to_string(m.sequence) + " is not valid JSON: " + error;
      ++bad;
      return;
    }
    flat.clear();
    record::FlattenJson(v, "", &flat);
    if (columns.empty()) {
      columns = {"log_time_ns", "publish_time_ns", "sequence"};
      for (const auto& [k, val] : flat) columns.push_back(k);
      for (std::size_t i = 0; i < columns.size(); ++i) column_index[columns[i]] = i;
      for (std::size_t i = 0; i < columns.size(); ++i)
        std::fprintf(out, "%s%s", i ? "," : "", CsvField(columns[i]).c_str());
      std::fprintf(out, "\n");
    }
    row.assign(columns.size(), std::string());
    row[0] = std::to_string(m.log_time);
    row[1] = std::to_string(m.publish_time);
    row[2] = std::to_string(m.sequence);
    for (const auto& [k, val] : flat) {
      auto it = column_index.find(k);
      if (it != column_index.end()) row[it->second] = val;
    }
    for (std::size_t i = 0; i < row.size(); ++i)
      std::fprintf(out, "%s%s", i ? "," : "", CsvField(row[i]).c_str());
    std::fprintf(out, "\n");
    ++rows;
  });
  if (out != stdout) std::fclose(out);
  bool known = false;
  std::string topics;
  for (const auto& [id, ch] : r.channels()) {
    known |= ch.topic == channel;
    topics += (topics.empty() ? "" : ", ") + ch.topic;
  }
  if (!known) {
    std::fprintf(stderr, "locomanip log: %s has no channel '%s' (channels: %s)\n", file.c_str(),
                 channel.c_str(), topics.empty() ? "none" : topics.c_str());
    return 2;
  }
  (void)found_channel;
  if (!first_error.empty())
    std::fprintf(stderr, "locomanip log: %llu messages not exported: %s\n",
                 static_cast<unsigned long long>(bad), first_error.c_str());
  for (const auto& e : r.errors()) std::fprintf(stderr, "locomanip log: damage: %s\n", e.c_str());
  std::fprintf(stderr, "locomanip log: exported %llu messages of %s (%zu columns) to %s\n",
               static_cast<unsigned long long>(rows), channel.c_str(), columns.size(), csv_path.c_str());
  return r.errors().empty() && bad == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"locomanip log: inspect and export MCAP recordings made by `locomanip record`"};
  app.require_subcommand(1);
  std::string file, channel, csv;
  bool json = false;
  CLI::App* info =
      app.add_subcommand("info", "channels, counts, rates, time span, sequence gaps, CRC errors");
  info->add_option("file", file, "MCAP file")->required();
  info->add_flag("--json", json, "one JSON object");
  CLI::App* exp = app.add_subcommand("export", "write one channel's fields as CSV");
  exp->add_option("file", file, "MCAP file")->required();
  exp->add_option("--channel", channel, "channel (topic) name")->required();
  exp->add_option("--csv", csv, "CSV file to write ('-' for stdout)")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (info->parsed()) return Info(file, json);
  return Export(file, channel, csv);
}

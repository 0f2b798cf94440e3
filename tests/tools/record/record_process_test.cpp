// locomanip record + locomanip log against a real publisher process: the recording holds every message of the
// ring channel and an increasing run of the latest-value channel's sequence numbers ending at the last one,
// with the payload fields the publisher wrote; `locomanip log info --json` reports the counts and `export`
// writes the CSV. Ordering between the processes is by events (the recorder's "recording" line, the
// publisher's exit), never by timing: the recorder drains every channel once more after SIGINT, and reads
// rings from the oldest retained message, so the result does not depend on how the processes were scheduled.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ipc/segment.hpp"
#include "locomanip/version.hpp"
#include "record/json.hpp"
#include "record/mcap_reader.hpp"

namespace locomanip::record {
namespace {

namespace fs = std::filesystem;

struct Child {
  pid_t pid = -1;
  int out = -1;  // its stdout
  int err = -1;  // its stderr
};

Child Spawn(const std::vector<std::string>& argv) {
  int out[2], err[2];
  EXPECT_EQ(::pipe2(out, O_CLOEXEC), 0);
  EXPECT_EQ(::pipe2(err, O_CLOEXEC), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  ::close(out[1]);
  ::close(err[1]);
  return Child{pid, out[0], err[0]};
}

std::string ReadAll(int fd) {
  std::string s;
  char b[4096];
  for (;;) {
    const ssize_t n = ::read(fd, b, sizeof(b));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    s.append(b, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return s;
}

// Reads fd until a line containing `marker` (or EOF). Returns what was read.
std::string ReadUntil(int fd, const std::string& marker) {
  std::string s;
  char c;
  while (s.find(marker) == std::string::npos || s.back() != '\n') {
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    s.push_back(c);
  }
  return s;
}

int Wait(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Runs to completion; returns the exit code, stdout in *out, stderr in *err.
int RunProgram(const std::vector<std::string>& argv, std::string* out, std::string* err = nullptr) {
  Child c = Spawn(argv);
  std::string e = ReadAll(c.err);  // small outputs: reading one pipe after the other cannot deadlock here
  *out = ReadAll(c.out);
  if (err) *err = e;
  return Wait(c.pid);
}

// A member's text: a string's value, any other value as JSON ("0", "true").
std::string Text(const Json& v) {
  return v.is_string() ? v.get<std::string>() : DumpJson(v);
}

const Json* ChannelInfo(const Json& info, const std::string& topic) {
  for (const auto& c : info.at("channels"))
    if (Text(c.at("topic")) == topic) return &c;
  return nullptr;
}

TEST(RecordProcess, RecordsEveryRingMessageAndTheLatestSequenceInOrder) {
  const std::string bin = std::getenv("LOCOMANIP_BIN_DIR");
  const std::string tests = std::getenv("LOCOMANIP_TEST_DIR");
  const std::string stack = "trec" + std::to_string(::getpid());
  ipc::UnlinkStack(stack);
  const fs::path dir = fs::temp_directory_path() / ("record_process_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "run.mcap").string();
  const std::string config = (dir / "deploy.yaml").string();
  std::ofstream(config) << "# a config file to be stored verbatim\nrate_hz: 500\n";
  constexpr int kCount = 400;

  // The recorder first (through the front command), then the publisher.
  Child rec = Spawn({bin + "/locomanip", "record", "--stack", stack, "--output", file, "--rescan-s", "0.005",
                     "--poll-ms", "0.2", "--chunk-size", "4096", "--config-file", config, "--json"});
  const std::string ready = ReadUntil(rec.err, "recording stack");
  ASSERT_NE(ready.find("recording stack '" + stack + "'"), std::string::npos) << ready;
  std::string pub_out;
  ASSERT_EQ(
      RunProgram({tests + "/record_test_publisher", stack, std::to_string(kCount), "1024", "100"}, &pub_out),
      0);
  ASSERT_EQ(::kill(rec.pid, SIGINT), 0);
  const std::string summary_json = ReadAll(rec.out);
  const std::string rec_err = ReadAll(rec.err);
  ASSERT_EQ(Wait(rec.pid), 0) << rec_err;

  Json summary;
  std::string error;
  ASSERT_TRUE(ParseJson(summary_json, &summary, &error)) << error << "\n" << summary_json;
  EXPECT_EQ(Text(summary.at("stop_reason")), "signal");

  // The recording itself.
  McapReader r(file);
  std::vector<Json> ring, latest;
  std::vector<uint64_t> latest_seq, ring_seq, latest_log_time;
  std::map<uint16_t, std::string> topic;
  for (const auto& [id, c] : r.channels()) topic[id] = c.topic;
  r.ReadAll([&](const MessageView& m) {
    // Channels are known from the summary before any message.
    Json v;
    std::string e;
    ASSERT_TRUE(ParseJson(m.data, &v, &e)) << e;
    if (topic[m.channel_id] == "log.pub") {
      ring_seq.push_back(m.sequence);
      ring.push_back(std::move(v));
    } else if (topic[m.channel_id] == "go2.state") {
      latest_seq.push_back(m.sequence);
      latest_log_time.push_back(m.log_time);
      latest.push_back(std::move(v));
    }
  });
  EXPECT_TRUE(r.intact()) << (r.errors().empty() ? r.summary_problem() : r.errors().front());
  ASSERT_EQ(ring.size(), static_cast<std::size_t>(kCount));
  for (int i = 1; i <= kCount; ++i) {
    const Json& e = ring[static_cast<std::size_t>(i - 1)];
    EXPECT_EQ(ring_seq[static_cast<std::size_t>(i - 1)], static_cast<uint64_t>(i));
    EXPECT_EQ(Text(e.at("header").at("seq")), std::to_string(i));
    EXPECT_EQ(Text(e.at("code")), std::to_string(i));
    EXPECT_DOUBLE_EQ(e.at("value0").get<double>(), 0.25 * i);
    EXPECT_EQ(Text(e.at("text")), "event " + std::to_string(i));
  }
  ASSERT_FALSE(latest.empty());
  EXPECT_EQ(latest_seq.back(), static_cast<uint64_t>(kCount));  // the last publication is always recorded
  for (std::size_t k = 0; k < latest.size(); ++k) {
    const uint64_t seq = latest_seq[k];
    if (k > 0) {
      EXPECT_GT(seq, latest_seq[k - 1]);
    }
    EXPECT_EQ(Text(latest[k].at("tick")), std::to_string(seq));
    EXPECT_FLOAT_EQ(static_cast<float>(latest[k].at("q").at(3).get<double>()),
                    0.5f * static_cast<float>(seq) + 3.0f);
    EXPECT_EQ(Text(latest[k].at("foot_force").at(2)), "-" + std::to_string(seq));
    EXPECT_EQ(latest_log_time[k], seq * 1000000u);  // log_time = the header stamp
  }
  // Channel metadata identifies the layout; the file's metadata has the build, the command line, the config.
  for (const auto& [id, c] : r.channels()) {
    EXPECT_EQ(c.message_encoding, "json");
    EXPECT_FALSE(c.metadata.at("layout_hash").empty());
    EXPECT_EQ(r.schemas().at(c.schema_id).encoding, "jsonschema");
  }
  EXPECT_EQ(r.channels().size(), 2u);
  bool build = false, cmdline = false, cfg = false;
  for (const auto& md : r.metadata()) {
    if (md.name == "locomanip.build") build = md.metadata.at("version") == kVersion;
    if (md.name == "locomanip.recording")
      cmdline = md.metadata.at("command_line").find("--stack " + stack) != std::string::npos;
    if (md.name == "locomanip.config_file")
      cfg = md.metadata.at("path") == config &&
            md.metadata.at("content") == "# a config file to be stored verbatim\nrate_hz: 500\n";
  }
  EXPECT_TRUE(build);
  EXPECT_TRUE(cmdline);
  EXPECT_TRUE(cfg);

  // locomanip log info --json reports the same counts; the ring lost nothing.
  std::string info_out;
  ASSERT_EQ(RunProgram({bin + "/locomanip", "log", "info", file, "--json"}, &info_out), 0) << info_out;
  Json info;
  ASSERT_TRUE(ParseJson(info_out, &info, &error)) << error << "\n" << info_out;
  EXPECT_EQ(Text(info.at("crc_errors")), "0");
  EXPECT_TRUE(info.at("intact").get<bool>());
  EXPECT_EQ(Text(info.at("messages")), std::to_string(ring.size() + latest.size()));
  const Json* ri = ChannelInfo(info, "log.pub");
  const Json* li = ChannelInfo(info, "go2.state");
  ASSERT_NE(ri, nullptr);
  ASSERT_NE(li, nullptr);
  EXPECT_EQ(Text(ri->at("messages")), std::to_string(kCount));
  EXPECT_EQ(Text(ri->at("gaps")), "0");
  EXPECT_EQ(Text(ri->at("lost_while_recording")), "0");
  EXPECT_EQ(Text(ri->at("last_seq")), std::to_string(kCount));
  EXPECT_EQ(Text(li->at("messages")), std::to_string(latest.size()));
  EXPECT_EQ(Text(li->at("last_seq")), std::to_string(kCount));
  EXPECT_EQ(Text(li->at("kind")), "latest");

  // locomanip log export --csv: a header row and one row per ring message.
  const std::string csv = (dir / "log.csv").string();
  std::string export_out, export_err;
  ASSERT_EQ(RunProgram({bin + "/locomanip", "log", "export", file, "--channel", "log.pub", "--csv", csv},
                       &export_out, &export_err),
            0)
      << export_err;
  std::ifstream in(csv);
  std::string header_line, first_row;
  std::getline(in, header_line);
  std::getline(in, first_row);
  int rows = 1;
  for (std::string l; std::getline(in, l);) ++rows;
  EXPECT_EQ(rows, kCount);
  EXPECT_EQ(header_line.rfind("log_time_ns,publish_time_ns,sequence,header.version,", 0), 0u) << header_line;
  EXPECT_NE(header_line.find(",code,value0,value1,text"), std::string::npos) << header_line;
  EXPECT_NE(first_row.find(",event 1"), std::string::npos) << first_row;
  // An unknown channel is a clear usage error.
  EXPECT_EQ(RunProgram({bin + "/locomanip", "log", "export", file, "--channel", "nope", "--csv", csv},
                       &export_out, &export_err),
            2);
  EXPECT_NE(export_err.find("no channel 'nope'"), std::string::npos) << export_err;

  ipc::UnlinkStack(stack);
  fs::remove_all(dir);
}

TEST(RecordProcess, LogInfoRefusesAForeignFile) {
  const std::string bin = std::getenv("LOCOMANIP_BIN_DIR");
  const fs::path file = fs::temp_directory_path() / ("foreign_" + std::to_string(::getpid()) + ".mcap");
  std::ofstream(file) << "PK\x03\x04 not a recording";
  std::string out, err;
  EXPECT_EQ(RunProgram({bin + "/locomanip-log", "info", file.string()}, &out, &err), 2);
  EXPECT_NE(err.find("is not an MCAP file"), std::string::npos) << err;
  fs::remove(file);
}

}  // namespace
}  // namespace locomanip::record

// Our MCAP files read by the MCAP project's own TypeScript reader (@mcap/core, tests/record/mcap_reference/):
// a recording (`locomanip supervisor --record`, the recorder as a process of the stack), a standalone one
// with uncompressed chunks (`locomanip-record --compression none`) and a black-box dump (SIGUSR1 to the
// supervisor) of a stack with one channel per message type holding seeded random messages
// (mcap_reference_publisher), so that every schema we write is in every file. check_mcap.mjs validates the
// CRCs, the summary and the chunk, message and metadata indexes with both of its readers (stream and
// indexed), and every message's JSON against its channel's JSON Schema; this test fails on anything it
// reports.
//
// Needs node (Debian: nodejs) and the pinned packages: `npm ci --prefix tests/record/mcap_reference`
// (tools/install-deps.sh does both). Without them the test fails and says so: it never skips.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "record/mcap_reader.hpp"
#include "record/message_layout.hpp"
#include "shell_command.hpp"
#include "stack_harness.hpp"

namespace locomanip::test {
namespace {

namespace fs = std::filesystem;

fs::path ReferenceDir() {
  return fs::path(std::getenv("LOCOMANIP_SOURCE_DIR")) / "tests/record/mcap_reference";
}

// Empty when node and the packages are there; otherwise what is missing and how to install it.
std::string MissingReferenceReader() {
  const std::string how =
      "install node and the reference reader with tools/install-deps.sh, or by hand: "
      "apt-get install nodejs npm && npm ci --prefix tests/record/mcap_reference";
  if (RunShell("node --version").exit_code != 0) return "node is not installed: " + how;
  for (const char* package : {"@mcap/core", "@mcap/nodejs", "@foxglove/wasm-zstd", "@foxglove/crc", "ajv"})
    if (!fs::exists(ReferenceDir() / "node_modules" / package / "package.json"))
      return std::string(package) + " is not installed in " + (ReferenceDir() / "node_modules").string() +
             ": " + how;
  return "";
}

// A fake process keeps the supervisor in STANDBY; the black box keeps the last 10 s.
std::string Deployment() {
  return R"(stack: {stack}
mode: simulation
supervisor:
  rate_hz: 100
  startup_timeout_s: 15
  black_box: {seconds: 10, after_s: 0.2, dir: "/tmp/locomanip_test_{stack}/bb"}
processes:
  - name: alpha
    executable: {test_bin}/fake_process
    rate_hz: 100
    restart: {policy: never}
)";
}

std::string OnlyMcapFile(const fs::path& dir) {
  std::string found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".mcap") found = found.empty() ? e.path().string() : "(more than one)";
  return found;
}

// A child process with its stderr on a pipe (*err_fd), the rest as ours.
pid_t SpawnWithStderr(const std::vector<std::string>& argv, int* err_fd) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 2);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  *err_fd = fds[0];
  return pid;
}

// Reads fd until `marker` has been read (true) or EOF (false); *seen holds what was read.
bool ReadUntil(int fd, const std::string& marker, std::string* seen) {
  char c;
  while (seen->find(marker) == std::string::npos) {
    const ssize_t n = ::read(fd, &c, 1);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    seen->push_back(c);
  }
  return true;
}

int WaitExitCode(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Kills and reaps a child the test did not get to stop (a failed ASSERT returns early).
struct ChildGuard {
  pid_t pid = -1;
  ~ChildGuard() {
    if (pid <= 0) return;
    ::kill(pid, SIGKILL);
    WaitExitCode(pid);
  }
};

// Every type with a field table is a schema of the file.
void ExpectEverySchema(const std::string& path) {
  record::McapReader r(path);
  std::set<std::string> schemas;
  for (const auto& [id, s] : r.schemas()) schemas.insert(s.name);
  for (const record::MessageLayout* m : record::AllMessageLayouts())
    EXPECT_EQ(schemas.count(m->type_name), 1u) << path << " has no schema " << m->type_name;
}

TEST(McapReference, TheReferenceReaderAcceptsARecordingAndABlackBoxDump) {
  const std::string missing = MissingReferenceReader();
  ASSERT_TRUE(missing.empty()) << missing;

  StackHarness h(Deployment());
  const fs::path dir = "/tmp/locomanip_test_" + h.stack();
  const fs::path bb_dir = dir / "bb";
  fs::remove_all(bb_dir);
  const std::string recording = (dir / "recording.mcap").string();
  fs::remove(recording);
  h.Start({"--record", recording});
  ASSERT_TRUE(h.WaitFor(
      [&](const auto& s) {
        const auto* rec = h.Process(s, "record");
        return s.running && s.status.mode == ipc::SafetyMode::kStandby && rec != nullptr &&
               rec->supervised.pid > 0;
      },
      30))
      << h.Log();

  // A second recording beside the supervisor's, standalone, with uncompressed chunks of 4 KiB: many chunks
  // and their indexes, and the writer's other chunk encoding.
  const std::string uncompressed = (dir / "uncompressed.mcap").string();
  int rec_err = -1;
  const pid_t standalone =
      SpawnWithStderr({BinDir() + "/locomanip-record", "--stack", h.stack(), "-o", uncompressed,
                       "--compression", "none", "--chunk-size", "4096", "-q"},
                      &rec_err);
  ASSERT_GT(standalone, 0);
  ChildGuard standalone_guard{standalone};
  std::string rec_log;
  ASSERT_TRUE(ReadUntil(rec_err, "recording stack", &rec_log)) << rec_log;  // its signal handlers are set

  // The publisher runs until the black box has attached to every one of its channels (the supervisor logs
  // each scan that attaches; the first sample of a latest channel is its newest message, taken in the same
  // cycle), then stops: the recorder polls at 1 kHz and drains every channel at its end, the black box holds
  // what it sampled.
  const pid_t publisher = ::fork();
  if (publisher == 0) {
    const std::string exe = TestBinDir() + "/mcap_reference_publisher";
    ::execl(exe.c_str(), exe.c_str(), h.stack().c_str(), "0", "20", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ASSERT_GT(publisher, 0);
  ChildGuard publisher_guard{publisher};
  const bool attached = h.WaitFor(
      [&](const auto&) {
        const std::string log = h.Log();
        for (const record::MessageLayout* m : record::AllMessageLayouts()) {
          const std::string type = m->type_name;
          if (log.find(" typed." + type.substr(type.rfind('.') + 1)) == std::string::npos) return false;
        }
        return true;
      },
      30);
  ::kill(publisher, SIGTERM);
  const int publisher_exit = WaitExitCode(publisher);
  publisher_guard.pid = -1;
  ASSERT_TRUE(attached) << h.Log();
  ASSERT_EQ(publisher_exit, 0) << h.Log();
  ASSERT_EQ(::kill(standalone, SIGINT), 0);  // it drains every channel once more, then finishes the file
  const int standalone_exit = WaitExitCode(standalone);
  standalone_guard.pid = -1;
  ASSERT_EQ(standalone_exit, 0) << rec_log;
  ::close(rec_err);
  ASSERT_EQ(::kill(h.pid(), SIGUSR1), 0);
  ASSERT_TRUE(
      h.WaitFor([&](const auto&) { return h.Log().find("black box written to ") != std::string::npos; }, 30))
      << h.Log();
  const std::string black_box = OnlyMcapFile(bb_dir);
  ASSERT_FALSE(black_box.empty()) << h.Log();
  ASSERT_EQ(h.Stop(), 0) << h.Log();  // SIGTERM: the recorder finishes its file
  ASSERT_TRUE(fs::exists(recording)) << h.Log();
  for (const std::string& file : {recording, uncompressed, black_box}) ExpectEverySchema(file);

  const CommandResult check = RunShell("node " + (ReferenceDir() / "check_mcap.mjs").string() + " " +
                                       recording + " " + uncompressed + " " + black_box);
  EXPECT_EQ(check.exit_code, 0) << check.output;
  std::printf("%s", check.output.c_str());  // the reader's one line per file, in the test's log
  if (!HasFailure()) fs::remove_all(dir);   // kept for a look when something failed
}

}  // namespace
}  // namespace locomanip::test

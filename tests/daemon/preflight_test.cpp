// The preflight checks (daemon/preflight/) against each misconfiguration they look for, set up for real where
// the test can (a forked child with lowered limits and no capabilities, an unwritable directory, a missing
// network interface, `lo` outside the robot's subnet, this kernel's SocketCAN) and through the injected
// environment otherwise (a fake sysfs tree, the clock's state, free space). Each asserts the finding and the
// text of its fix.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/timex.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "daemon/preflight/can_check.hpp"
#include "daemon/preflight/clock_check.hpp"
#include "daemon/preflight/cpu_checks.hpp"
#include "daemon/preflight/cpu_list.hpp"
#include "daemon/preflight/criticality.hpp"
#include "daemon/preflight/network_check.hpp"
#include "daemon/preflight/rt_limits_check.hpp"
#include "daemon/preflight/shm_check.hpp"
#include "daemon/preflight/startup_checks.hpp"
#include "daemon/supervisor/deployment_config.hpp"

namespace locomanip::preflight {
namespace {

namespace fs = std::filesystem;

// A directory of the test's own, removed at the end.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/locomanip_preflight_XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    for (const auto& e : fs::recursive_directory_iterator(path_, ec))
      fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  // Writes `text` to path/relative, creating the directories.
  void Write(const std::string& relative, const std::string& text) const {
    const fs::path p = fs::path(path_) / relative;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text << "\n";
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

daemon::DeploymentConfig Deployment(const std::string& yaml) {
  return daemon::ParseDeploymentConfig(yaml, "/etc/locomanip/test.yaml");
}

Finding Find(const Findings& all, const std::string& check) {
  for (const auto& f : all)
    if (f.check == check) return f;
  ADD_FAILURE() << "no finding " << check;
  return {};
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// An environment where nothing is real: limits, capabilities (a fake /proc/self/status), sysfs.
Environment Fake(const TempDir& dir, rlim_t rtprio, rlim_t memlock,
                 const std::string& cap_eff = "0000000000000000") {
  Environment env = Environment::Real();
  env.sysfs_root = dir.path() + "/sys";
  env.procfs_root = dir.path() + "/proc";
  dir.Write("proc/self/status", "Name:\tfake\nCapEff:\t" + cap_eff);
  env.get_rlimit = [rtprio, memlock](int resource, struct rlimit* l) {
    l->rlim_cur = l->rlim_max = resource == RLIMIT_RTPRIO ? rtprio : memlock;
    return 0;
  };
  return env;
}

const char* kRtDeployment = R"(mode: production
supervisor: {rt: {fifo_priority: 50, lock_memory: true}}
processes:
  - {name: nmpc, executable: x, rt: {fifo_priority: 80, cpus: [2]}}
  - {name: wbc, executable: x, rt: {cpus: [3]}}
)";

TEST(PreflightRtLimits, AnRtprioBelowTheHighestPriorityAskedForIsACriticalProblemWithTheLimitsFix) {
  TempDir dir;
  const Findings f = RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 10, RLIM_INFINITY));
  const Finding r = Find(f, "rt.rtprio");
  EXPECT_EQ(r.status, Status::kProblem) << r.detail;
  EXPECT_TRUE(r.critical);
  EXPECT_TRUE(Has(r.detail, "RLIMIT_RTPRIO is 10")) << r.detail;
  EXPECT_TRUE(Has(r.detail, "priority 80 (nmpc's rt.fifo_priority)")) << r.detail;
  EXPECT_TRUE(Has(r.fix, "LimitRTPRIO=95")) << r.fix;
  EXPECT_TRUE(Has(r.fix, "/etc/security/limits.d/")) << r.fix;
  EXPECT_EQ(Find(f, "rt.memlock").status, Status::kOk);
  EXPECT_EQ(ArmBlocker(f).rfind("preflight rt.rtprio: RLIMIT_RTPRIO is 10", 0), 0u) << ArmBlocker(f);
}

TEST(PreflightRtLimits, CapSysNiceAndCapIpcLockOverrideLowLimits) {
  TempDir dir;
  const uint64_t caps = (1ull << kCapSysNice) | (1ull << kCapIpcLock);
  char hex[32];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(caps));
  const Findings f = RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 0, 65536, hex));
  EXPECT_EQ(Find(f, "rt.rtprio").status, Status::kOk);
  EXPECT_TRUE(Has(Find(f, "rt.rtprio").detail, "CAP_SYS_NICE"));
  EXPECT_EQ(Find(f, "rt.memlock").status, Status::kOk);
  EXPECT_TRUE(Has(Find(f, "rt.memlock").detail, "CAP_IPC_LOCK"));
}

TEST(PreflightRtLimits, AFiniteMemlockWithLockMemoryIsAProblemAndInSimulationEveryShortfallIsAWarning) {
  TempDir dir;
  const Finding prod = Find(RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, 8 << 20)), "rt.memlock");
  EXPECT_EQ(prod.status, Status::kProblem);
  EXPECT_TRUE(prod.critical);
  EXPECT_TRUE(Has(prod.detail, "RLIMIT_MEMLOCK is 8388608 bytes")) << prod.detail;
  EXPECT_TRUE(Has(prod.detail, "supervisor")) << prod.detail;
  EXPECT_TRUE(Has(prod.fix, "LimitMEMLOCK=infinity")) << prod.fix;
  EXPECT_TRUE(Has(prod.fix, "memlock unlimited")) << prod.fix;

  std::string sim = kRtDeployment;
  sim.replace(0, std::string("mode: production").size(), "mode: simulation");
  const Findings f = RunLocalChecks(Deployment(sim), Fake(dir, 0, 8 << 20));
  for (const char* check : {"rt.rtprio", "rt.memlock"}) {
    EXPECT_EQ(Find(f, check).status, Status::kWarning) << check;
    EXPECT_FALSE(Find(f, check).critical) << check;
    EXPECT_TRUE(Has(Find(f, check).detail, "a warning in a simulation deployment")) << Find(f, check).detail;
  }
  EXPECT_EQ(ArmBlocker(f), "");
}

// The real thing: a forked child lowers its limits with setrlimit and (as root) gives up every capability by
// becoming nobody, then runs the checks with the real getrlimit and /proc/self/status.
TEST(PreflightRtLimits, AChildWithLoweredLimitsAndNoCapabilitiesFindsBoth) {
  // Lowering needs no privilege; raising a hard limit does (CAP_SYS_RESOURCE, which this VM's root lacks).
  struct rlimit current {};
  ASSERT_EQ(::getrlimit(RLIMIT_RTPRIO, &current), 0);
  const rlim_t low = std::min<rlim_t>(5, current.rlim_max);
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(pipe_fd[0]);
    const struct rlimit rtprio { low, low }, memlock{65536, 65536};
    if (::setrlimit(RLIMIT_RTPRIO, &rtprio) != 0 || ::setrlimit(RLIMIT_MEMLOCK, &memlock) != 0) ::_exit(3);
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0))
      ::_exit(4);
    std::string out;
    for (const auto& f : RunLocalChecks(Deployment(kRtDeployment)))
      if (f.check.rfind("rt.", 0) == 0)
        out += f.check + "|" + ToString(f.status) + "|" + (f.critical ? "1" : "0") + "|" + f.detail + "|" +
               f.fix + "\n";
    if (::write(pipe_fd[1], out.data(), out.size()) != static_cast<ssize_t>(out.size())) ::_exit(5);
    ::_exit(0);
  }
  ::close(pipe_fd[1]);
  std::string report;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof(buf))) > 0;)
    report.append(buf, static_cast<std::size_t>(n));
  ::close(pipe_fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  EXPECT_TRUE(
      Has(report, "rt.rtprio|problem|1|RLIMIT_RTPRIO is " + std::to_string(low) + " and no CAP_SYS_NICE"))
      << report;
  EXPECT_TRUE(Has(report, "rt.memlock|problem|1|RLIMIT_MEMLOCK is 65536 bytes and no CAP_IPC_LOCK"))
      << report;
  EXPECT_TRUE(Has(report, "prlimit --pid $$ --rtprio=95")) << report;
}

// sysfs as the kernel lays it out, for CPUs 0-3 with cpufreq on 2 and 3.
void FakeCpus(const TempDir& dir, const std::string& present, const std::string& online,
              const std::string& isolated) {
  dir.Write("sys/devices/system/cpu/present", present);
  dir.Write("sys/devices/system/cpu/online", online);
  dir.Write("sys/devices/system/cpu/isolated", isolated);
}

TEST(PreflightCpus, APowersaveGovernorOnAPinnedCpuIsFoundWithTheFix) {
  TempDir dir;
  FakeCpus(dir, "0-3", "0-3", "2-3");
  dir.Write("sys/devices/system/cpu/cpu2/cpufreq/scaling_governor", "powersave");
  dir.Write("sys/devices/system/cpu/cpu3/cpufreq/scaling_governor", "performance");
  const Findings f = RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, RLIM_INFINITY));
  const Finding g = Find(f, "cpu.governor");
  EXPECT_EQ(g.status, Status::kProblem) << g.detail;
  EXPECT_FALSE(g.critical) << "a slow governor is no reason to refuse arming";
  EXPECT_TRUE(Has(g.detail, "cpu2 powersave")) << g.detail;
  EXPECT_TRUE(Has(g.fix, "cpupower frequency-set -g performance")) << g.fix;
  EXPECT_TRUE(Has(g.fix, "/sys/devices/system/cpu/cpu2/cpufreq/scaling_governor")) << g.fix;
  EXPECT_FALSE(Has(g.fix, "cpu3/")) << g.fix;
  EXPECT_EQ(Find(f, "cpu.online").status, Status::kOk);
  EXPECT_EQ(Find(f, "cpu.isolated").status, Status::kOk);

  dir.Write("sys/devices/system/cpu/cpu2/cpufreq/scaling_governor", "performance");
  EXPECT_EQ(
      Find(RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, RLIM_INFINITY)), "cpu.governor").status,
      Status::kOk);
}

TEST(PreflightCpus, NoCpufreqAtAllIsNotApplicableAndSaysSo) {
  TempDir dir;
  FakeCpus(dir, "0-3", "0-3", "");
  const Finding g =
      Find(RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, RLIM_INFINITY)), "cpu.governor");
  EXPECT_EQ(g.status, Status::kNotApplicable);
  EXPECT_TRUE(Has(g.detail, "no cpufreq")) << g.detail;
  EXPECT_TRUE(Has(g.detail, "virtual machine")) << g.detail;
}

TEST(PreflightCpus, APinnedCpuThatIsMissingOrOfflineIsACriticalProblemNamingWhoPinsIt) {
  TempDir dir;
  FakeCpus(dir, "0-2", "0-1", "");
  const Finding c =
      Find(RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, RLIM_INFINITY)), "cpu.online");
  EXPECT_EQ(c.status, Status::kProblem);
  EXPECT_TRUE(c.critical);
  EXPECT_TRUE(Has(c.detail, "CPU 3 (wbc): no such CPU")) << c.detail;
  EXPECT_TRUE(Has(c.detail, "CPU 2 (nmpc): offline")) << c.detail;
  EXPECT_TRUE(Has(c.fix, "rt.cpus")) << c.fix;
  EXPECT_TRUE(Has(c.fix, "echo 1 > /sys/devices/system/cpu/cpu2/online")) << c.fix;
}

TEST(PreflightCpus, ANonIsolatedPinnedCpuIsAWarningUnlessTheDeploymentRequiresIsolation) {
  TempDir dir;
  FakeCpus(dir, "0-3", "0-3", "2");
  const Finding w =
      Find(RunLocalChecks(Deployment(kRtDeployment), Fake(dir, 95, RLIM_INFINITY)), "cpu.isolated");
  EXPECT_EQ(w.status, Status::kWarning);
  EXPECT_FALSE(w.critical);
  EXPECT_TRUE(Has(w.detail, "CPU 3 (wbc): not isolated")) << w.detail;
  EXPECT_TRUE(Has(w.fix, "isolcpus=3 nohz_full=3")) << w.fix;

  const std::string required = std::string(kRtDeployment) + "variables: {require_isolated_cpus: \"true\"}\n";
  const Finding p = Find(RunLocalChecks(Deployment(required), Fake(dir, 95, RLIM_INFINITY)), "cpu.isolated");
  EXPECT_EQ(p.status, Status::kProblem);
  EXPECT_TRUE(p.critical);
  EXPECT_TRUE(Has(p.detail, "require_isolated_cpus")) << p.detail;
}

TEST(PreflightCpuList, ParsesAndFormatsTheKernelsRanges) {
  EXPECT_EQ(ParseCpuList("0-2,5,7-8"), (std::set<int>{0, 1, 2, 5, 7, 8}));
  EXPECT_EQ(ParseCpuList(""), std::set<int>{});
  EXPECT_FALSE(ParseCpuList("0-x"));
  EXPECT_FALSE(ParseCpuList("3-1"));
  EXPECT_EQ(FormatCpuList({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
}

std::string DriverDeployment(const std::string& mode, const std::string& interface) {
  return "mode: " + mode +
         "\nprocesses:\n  - {name: go2-driver, executable: locomanip-go2-driver, args: "
         "[\"--domain\", \"0\", \"--interface\", \"" +
         interface + "\"]}\n";
}

TEST(PreflightNetwork, AMissingDdsInterfaceIsACriticalProblemNamingItAndTheKey) {
  const Finding n =
      Find(RunLocalChecks(Deployment(DriverDeployment("production", "lmnoif0"))), "dds.interface");
  EXPECT_EQ(n.status, Status::kProblem);
  EXPECT_TRUE(n.critical);
  EXPECT_TRUE(Has(n.detail, "no network interface 'lmnoif0'")) << n.detail;
  EXPECT_TRUE(Has(n.detail, "lo")) << "the interfaces there are should be listed: " << n.detail;
  EXPECT_TRUE(Has(n.fix, "--interface")) << n.fix;
  EXPECT_TRUE(Has(n.fix, "dds_interface")) << n.fix;
  EXPECT_TRUE(Has(n.fix, "/etc/locomanip/test.yaml")) << n.fix;
}

TEST(PreflightNetwork, LoIsUpButOutsideTheRobotsSubnet) {
  const std::string yaml =
      "mode: production\nvariables: {dds_interface: lo, dds_domain: \"0\", robot_subnet: 192.168.123.0/24}\n"
      "processes: []\n";
  const Finding n = Find(RunLocalChecks(Deployment(yaml)), "dds.interface");
  EXPECT_EQ(n.status, Status::kProblem) << n.detail;
  EXPECT_TRUE(n.critical);
  EXPECT_TRUE(Has(n.detail, "lo is up but carries 127.0.0.1/8, none in the robot's subnet 192.168.123.0/24"))
      << n.detail;
  EXPECT_TRUE(Has(n.fix, "ip addr add 192.168.123.99/24 dev lo")) << n.fix;

  // The same interface in a subnet it is in; and without a subnet (the simulation deployments).
  std::string inside = yaml;
  inside.replace(inside.find("192.168.123.0/24"), 16, "127.0.0.0/8");
  EXPECT_EQ(Find(RunLocalChecks(Deployment(inside)), "dds.interface").status, Status::kOk);
  const Finding sim = Find(RunLocalChecks(Deployment(DriverDeployment("simulation", "lo"))), "dds.interface");
  EXPECT_EQ(sim.status, Status::kOk) << sim.detail;
  EXPECT_TRUE(Has(sim.detail, "no robot_subnet required")) << sim.detail;
}

TEST(PreflightNetwork, ADownInterfaceAndOneWithoutCarrierAreProblems) {
  Environment env = Environment::Real();
  env.interfaces = [] {
    NetInterface down{"enp3s0", false, false, {}};
    NetInterface unplugged{"enp4s0", true, false, {{0xC0A87B63u, 24}}};
    return std::vector<NetInterface>{down, unplugged};
  };
  const Finding d =
      Find(RunLocalChecks(Deployment(DriverDeployment("production", "enp3s0")), env), "dds.interface");
  EXPECT_EQ(d.status, Status::kProblem);
  EXPECT_TRUE(Has(d.detail, "enp3s0 is down")) << d.detail;
  EXPECT_EQ(d.fix, "ip link set enp3s0 up");
  const Finding u =
      Find(RunLocalChecks(Deployment(DriverDeployment("production", "enp4s0")), env), "dds.interface");
  EXPECT_EQ(u.status, Status::kProblem);
  EXPECT_TRUE(Has(u.detail, "no carrier")) << u.detail;
  EXPECT_TRUE(Has(u.fix, "cable")) << u.fix;
}

TEST(PreflightNetwork, ParsesSubnets) {
  const auto s = ParseSubnet("192.168.123.7/24");
  ASSERT_TRUE(s);
  EXPECT_EQ(FormatIpv4(s->network), "192.168.123.0");
  EXPECT_TRUE(s->Contains(0xC0A87BA1u));   // 192.168.123.161
  EXPECT_FALSE(s->Contains(0xC0A87CA1u));  // 192.168.124.161
  EXPECT_FALSE(ParseSubnet("192.168.123.0"));
  EXPECT_FALSE(ParseSubnet("192.168.123.0/33"));
}

// This kernel has no SocketCAN (platform.md): a deployment that needs it gets a problem, not a crash. On a
// kernel that has it, the interface named does not exist: a problem too.
TEST(PreflightCan, ASocketCanLinkThisMachineCannotOpenIsAProblemNotACrash) {
  const std::string yaml = "mode: production\nvariables: {can_interface: lmnocan0}\nprocesses: []\n";
  const Finding c = Find(RunLocalChecks(Deployment(yaml)), "can.interface");
  EXPECT_EQ(c.status, Status::kProblem) << c.detail;
  EXPECT_TRUE(c.critical);
  EXPECT_TRUE(
      Has(c.detail, ProbeCanSocket() != 0 ? "this kernel has no usable SocketCAN" : "no network interface"))
      << c.detail;
  EXPECT_TRUE(Has(c.fix, "ip link set lmnocan0 type can bitrate 1000000 && ip link set lmnocan0 up"))
      << c.fix;
}

TEST(PreflightCan, ACanInterfaceThatIsDownOrNotCanInAFakeSysfs) {
  TempDir dir;
  Environment env = Environment::Real();
  env.sysfs_root = dir.path() + "/sys";
  env.can_socket_errno = [] { return 0; };
  const std::string yaml =
      "mode: production\nprocesses:\n  - {name: arm, executable: /usr/bin/locomanip-kinova-driver, "
      "args: [\"--transport\", \"socketcan\", \"--can-interface\", \"can1\"]}\n";
  const auto check = [&] { return Find(RunLocalChecks(Deployment(yaml), env), "can.interface"); };
  EXPECT_TRUE(Has(check().detail, "no network interface 'can1'"));
  dir.Write("sys/class/net/can1/type", "280");
  dir.Write("sys/class/net/can1/flags", "0x80");
  const Finding down = check();
  EXPECT_EQ(down.status, Status::kProblem);
  EXPECT_TRUE(Has(down.detail, "can1 is down")) << down.detail;
  EXPECT_TRUE(Has(down.detail, "process arm's --transport / --can-interface")) << down.detail;
  EXPECT_EQ(down.fix, "`ip link set can1 type can bitrate 1000000 && ip link set can1 up`");
  dir.Write("sys/class/net/can1/flags", "0x40081");
  EXPECT_EQ(check().status, Status::kOk) << check().detail;
  dir.Write("sys/class/net/can1/type", "1");
  EXPECT_TRUE(Has(check().detail, "not a CAN interface")) << check().detail;
  // The stand-in transport of the simulation deployments needs none of it.
  const std::string datagram =
      "mode: simulation\nprocesses:\n  - {name: arm, executable: locomanip-kinova-driver, "
      "args: [\"--transport\", \"datagram\"]}\n";
  EXPECT_EQ(Find(RunLocalChecks(Deployment(datagram), env), "can.interface").status, Status::kNotApplicable);
}

TEST(PreflightClock, AnUnsynchronisedClockIsAWarningWithTheFixNeverCritical) {
  Environment env = Environment::Real();
  env.clock_sync = [] { return ClockSyncState{0, TIME_ERROR, STA_UNSYNC, 16'000'000, 16'000'000}; };
  const Finding w = Find(RunLocalChecks(Deployment("mode: production\nprocesses: []\n"), env), "clock.sync");
  EXPECT_EQ(w.status, Status::kWarning);
  EXPECT_FALSE(w.critical);
  EXPECT_TRUE(Has(w.detail, "TIME_ERROR, STA_UNSYNC set")) << w.detail;
  EXPECT_TRUE(Has(w.fix, "systemctl enable --now systemd-timesyncd")) << w.fix;
  EXPECT_TRUE(Has(w.fix, "chrony")) << w.fix;

  env.clock_sync = [] { return ClockSyncState{0, TIME_OK, STA_PLL, 20'000, 500}; };
  EXPECT_EQ(CheckClockSync(env).status, Status::kOk);
  env.clock_sync = [] { return ClockSyncState{EPERM, 0, 0, 0, 0}; };
  EXPECT_EQ(CheckClockSync(env).status, Status::kCannotCheck);
}

const char* kShmDeployment = "stack: probe_t\nmode: simulation\nprocesses: []\n";

// As root, permissions do not stop a writer: the check runs in a child that became nobody.
Finding ShmFindingAsNobody(const std::string& shm_dir) {
  int pipe_fd[2];
  if (::pipe(pipe_fd) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(pipe_fd[0]);
    if (::geteuid() == 0 && (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0))
      ::_exit(4);
    Environment env = Environment::Real();
    env.shm_dir = shm_dir;
    const Finding f = Find(RunLocalChecks(Deployment(kShmDeployment), env), "shm");
    const std::string out =
        std::string(ToString(f.status)) + "|" + (f.critical ? "1" : "0") + "|" + f.detail + "|" + f.fix;
    if (::write(pipe_fd[1], out.data(), out.size()) != static_cast<ssize_t>(out.size())) ::_exit(5);
    ::_exit(0);
  }
  ::close(pipe_fd[1]);
  std::string report;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof(buf))) > 0;)
    report.append(buf, static_cast<std::size_t>(n));
  ::close(pipe_fd[0]);
  ::waitpid(pid, nullptr, 0);
  Finding f{"shm"};
  const auto a = report.find('|'), b = report.find('|', a + 1), c = report.find('|', b + 1);
  if (c == std::string::npos) return f;
  f.status = report.substr(0, a) == "problem" ? Status::kProblem : Status::kOk;
  f.critical = report.substr(a + 1, b - a - 1) == "1";
  f.detail = report.substr(b + 1, c - b - 1);
  f.fix = report.substr(c + 1);
  return f;
}

TEST(PreflightShm, AnUnwritableDirectoryIsACriticalProblemEvenInSimulation) {
  TempDir dir;
  const std::string shm = dir.path() + "/shm";
  fs::create_directory(shm);
  ::chmod(dir.path().c_str(), 0755);
  ::chmod(shm.c_str(), 0555);
  const Finding f = ShmFindingAsNobody(shm);
  EXPECT_EQ(f.status, Status::kProblem) << f.detail;
  EXPECT_TRUE(f.critical);
  EXPECT_TRUE(Has(f.detail, "creating " + shm + "/locomanip.probe_t.preflight-")) << f.detail;
  EXPECT_TRUE(Has(f.detail, "Permission denied")) << f.detail;
  EXPECT_TRUE(Has(f.fix, "chmod 1777 " + shm)) << f.fix;

  ::chmod(shm.c_str(), 01777);
  EXPECT_EQ(ShmFindingAsNobody(shm).status, Status::kOk);
  EXPECT_TRUE(fs::is_empty(shm)) << "the probe segment was left behind";
}

TEST(PreflightShm, AMissingDirectoryOrTooLittleRoomIsAProblem) {
  TempDir dir;
  Environment env = Environment::Real();
  env.shm_dir = dir.path() + "/absent";
  const Finding missing = Find(RunLocalChecks(Deployment(kShmDeployment), env), "shm");
  EXPECT_EQ(missing.status, Status::kProblem);
  EXPECT_TRUE(Has(missing.detail, "No such file or directory")) << missing.detail;
  EXPECT_TRUE(Has(missing.fix, "mount -t tmpfs")) << missing.fix;

  env.shm_dir = dir.path();
  env.free_bytes = [](const std::string&, uint64_t* bytes) {
    *bytes = 100 * 1024;
    return true;
  };
  const Finding full = Find(RunLocalChecks(Deployment(kShmDeployment), env), "shm");
  EXPECT_EQ(full.status, Status::kProblem);
  EXPECT_TRUE(full.critical);
  EXPECT_TRUE(Has(full.detail, "0.1 MiB free, stack 'probe_t' needs at most 0.9 MiB (15 segments"))
      << full.detail;
  EXPECT_TRUE(Has(full.fix, "mount -o remount,size=1G")) << full.fix;
  EXPECT_EQ(StackSegmentsBoundBytes(7), (7 + 14 + 8) * 65536u);
}

}  // namespace
}  // namespace locomanip::preflight

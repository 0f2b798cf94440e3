#include "tools/check/dds_domain_check.hpp"

#include <map>
#include <stdexcept>
#include <thread>

#include "drivers/go2/dds_link.hpp"
#include "drivers/go2/foreign_writer_watch.hpp"

namespace locomanip::tools {
namespace {

using preflight::Finding;
using preflight::Status;

preflight::Findings Both(Status status, const std::string& detail) {
  return {Finding{"dds.lowstate", status, false, detail, ""},
          Finding{"dds.lowcmd_writers", status, false, detail, ""}};
}

}  // namespace

preflight::Findings CheckDdsDomain(const preflight::DeploymentFacts& f, bool interface_ready,
                                   std::chrono::milliseconds wait) {
  if (!f.dds_configured) return Both(Status::kNotApplicable, "no Go2 DDS link in the deployment");
  if (!interface_ready)
    return Both(Status::kCannotCheck,
                "the interface " + f.dds_interface + " is not ready (see dds.interface)");
  const std::string domain =
      "domain " + std::to_string(f.dds_domain) + " on " +
      (f.dds_interface.empty() ? std::string("Cyclone's choice of interface") : f.dds_interface);
  go2::Go2DdsConfig cfg;
  cfg.domain_id = f.dds_domain;
  cfg.network_interface = f.dds_interface;
  std::map<std::string, go2::ForeignWriter> foreign;  // by writer GUID, every one seen during the wait
  uint32_t lowstate_writers = 0;
  try {
    go2::Go2DdsParticipant participant(cfg);
    go2::LowStateReader lowstate(participant);
    go2::LowCmdWriterWatch watch(participant);
    const auto deadline = std::chrono::steady_clock::now() + wait;
    do {
      for (const auto& w : watch.Poll()) foreign.emplace(w.writer_guid, w);
      lowstate_writers = lowstate.matched_writers();
      if (lowstate_writers > 0 && !foreign.empty()) break;  // nothing more to learn
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (std::chrono::steady_clock::now() < deadline);
  } catch (const std::runtime_error& e) {
    return Both(Status::kCannotCheck, std::string("cannot join ") + domain + ": " + e.what());
  }
  const std::string waited = std::to_string(wait.count()) + " ms";
  Finding state{"dds.lowstate"};
  if (lowstate_writers > 0) {
    state.detail = std::to_string(lowstate_writers) + " rt/lowstate writer(s) on " + domain +
                   ": the robot (or a simulator) is there";
  } else if (f.has_simulator) {
    state.status = Status::kNotApplicable;
    state.detail = "no rt/lowstate writer on " + domain + " within " + waited +
                   ": the deployment's own simulator publishes it once the stack runs";
  } else {
    state.status = Status::kProblem;
    state.detail =
        "no rt/lowstate writer on " + domain + " within " + waited + ": the robot is not reachable";
    state.fix =
        "power the robot and check its cable; its address is 192.168.123.161 (`ping 192.168.123.161`); "
        "the real robot is on domain 0, a simulator on 1 (" +
        f.dds_source + ")";
  }
  Finding writers{"dds.lowcmd_writers"};
  if (foreign.empty()) {
    writers.detail = "no rt/lowcmd writer on " + domain + " within " + waited;
  } else {
    writers.status = Status::kProblem;
    writers.detail = go2::ForeignCommanderReason(f.dds_domain) + " " + std::to_string(foreign.size()) +
                     " rt/lowcmd writer(s):";
    for (const auto& [guid, w] : foreign) writers.detail += " " + go2::Describe(w) + ";";
    writers.detail.pop_back();
    writers.fix =
        "release the Go2's sport mode (drivers/go2/README.md, 'Real-robot bring-up') or stop the program "
        "named; if it is a locomanip-go2-driver, a stack is already running on this domain (systemctl "
        "stop locomanip, or give this deployment another dds_domain)";
  }
  return {state, writers};
}

}  // namespace locomanip::tools

#include "tools/check/check_runner.hpp"

#include "daemon/preflight/clock_check.hpp"
#include "daemon/preflight/criticality.hpp"
#include "daemon/preflight/deployment_facts.hpp"
#include "daemon/preflight/startup_checks.hpp"
#include "tools/check/config_check.hpp"
#include "tools/check/dds_domain_check.hpp"
#include "tools/check/process_args_check.hpp"

namespace locomanip::tools {

preflight::Findings RunAllChecks(const CheckOptions& o) {
  LoadedDeployment loaded = CheckDeploymentConfig(o.config_path, o.overrides);
  preflight::Findings out{loaded.finding};
  if (!loaded.config) {
    for (const char* check :
         {"config.processes", "rt.rtprio", "rt.memlock", "cpu.online", "cpu.isolated", "cpu.governor",
          "dds.interface", "can.interface", "shm", "dds.lowstate", "dds.lowcmd_writers"})
      out.push_back(
          {check, preflight::Status::kCannotCheck, false, "needs the deployment, which did not load", ""});
    out.push_back(preflight::CheckClockSync(o.env));
    preflight::ApplyMode(&out, false);
    return out;
  }
  daemon::DeploymentConfig& config = *loaded.config;
  if (!o.stack.empty()) config.stack = o.stack;
  if (o.bin_dir.empty())
    out.push_back(
        {"config.processes", preflight::Status::kNotApplicable, false, "not checked (no bin_dir)", ""});
  else
    out.push_back(CheckProcessArguments(config, o.bin_dir));
  for (auto& f : preflight::RunLocalChecks(config, o.env)) out.push_back(std::move(f));
  const preflight::DeploymentFacts facts = preflight::GatherFacts(config);
  if (o.dds) {
    bool interface_ready = true;
    for (const auto& f : out)
      if (f.check == "dds.interface") interface_ready = f.status != preflight::Status::kProblem;
    for (auto& f : CheckDdsDomain(facts, interface_ready, o.dds_wait)) out.push_back(std::move(f));
  } else {
    for (const char* check : {"dds.lowstate", "dds.lowcmd_writers"})
      out.push_back({check, preflight::Status::kNotApplicable, false, "not checked (--no-dds)", ""});
  }
  preflight::ApplyMode(&out, facts.production);
  return out;
}

}  // namespace locomanip::tools

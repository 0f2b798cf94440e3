#include "daemon/preflight/deployment_facts.hpp"

#include <cstdlib>
#include <filesystem>

namespace locomanip::preflight {
namespace {

bool IsProgram(const daemon::ProcessConfig& p, const std::string& program) {
  return std::filesystem::path(p.executable).filename().string() == program;
}

// The value after `option` in args ("--domain", "1"), or nullopt.
std::optional<std::string> Option(const std::vector<std::string>& args, const std::string& option) {
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == option) return args[i + 1];
  for (const auto& a : args)
    if (a.rfind(option + "=", 0) == 0) return a.substr(option.size() + 1);
  return std::nullopt;
}

std::optional<std::string> Variable(const daemon::DeploymentConfig& c, const std::string& name) {
  auto it = c.variables.find(name);
  if (it == c.variables.end()) return std::nullopt;
  return it->second;
}

void AddRt(DeploymentFacts* f, const runtime::RtSettings& rt, const std::string& who) {
  if (rt.fifo_priority > f->max_fifo_priority) {
    f->max_fifo_priority = rt.fifo_priority;
    f->max_fifo_owner = who;
  }
  if (rt.lock_memory) f->lock_memory_owners.push_back(who);
  for (int cpu : rt.cpus) f->pinned_cpus[cpu].push_back(who);
}

uint32_t ParseDomain(const std::string& text, uint32_t fallback) {
  char* end = nullptr;
  const unsigned long v = std::strtoul(text.c_str(), &end, 10);
  return (text.empty() || *end != '\0' || v > 232) ? fallback : static_cast<uint32_t>(v);
}

// The Go2 link: the driver's options (its defaults are the simulator's, drivers/go2/driver_main.cpp), else
// the deployment's variables.
void GatherDds(DeploymentFacts* f, const daemon::DeploymentConfig& c) {
  const std::string file = c.source_path.empty() ? "the deployment" : c.source_path;
  for (const auto& p : c.processes) {
    if (!IsProgram(p, "locomanip-go2-driver")) continue;
    f->dds_configured = true;
    f->dds_interface = Option(p.args, "--interface").value_or("lo");
    f->dds_domain = ParseDomain(Option(p.args, "--domain").value_or("1"), 1);
    f->dds_source = "process " + p.name + "'s --interface / --domain in " + file;
    break;
  }
  if (!f->dds_configured && (Variable(c, "dds_interface") || Variable(c, "dds_domain"))) {
    f->dds_configured = true;
    f->dds_interface = Variable(c, "dds_interface").value_or("");
    f->dds_domain = ParseDomain(Variable(c, "dds_domain").value_or("0"), 0);
    f->dds_source = "variables dds_interface / dds_domain in " + file;
  }
  f->robot_subnet = Variable(c, "robot_subnet").value_or("");
}

void GatherCan(DeploymentFacts* f, const daemon::DeploymentConfig& c) {
  const std::string file = c.source_path.empty() ? "the deployment" : c.source_path;
  for (const auto& p : c.processes) {
    if (!IsProgram(p, "locomanip-kinova-driver")) continue;
    f->can_transport = Option(p.args, "--transport").value_or("datagram");
    f->can_interface = Option(p.args, "--can-interface").value_or("can0");
    f->can_source = "process " + p.name + "'s --transport / --can-interface in " + file;
    return;
  }
  if (auto v = Variable(c, "can_interface"); v && !v->empty()) {
    f->can_transport = "socketcan";
    f->can_interface = *v;
    f->can_source = "variable can_interface in " + file;
  }
}

}  // namespace

DeploymentFacts GatherFacts(const daemon::DeploymentConfig& c) {
  DeploymentFacts f;
  f.production = c.mode == daemon::DeploymentMode::kProduction;
  f.source_path = c.source_path;
  f.stack = c.stack;
  f.process_count = c.processes.size();
  AddRt(&f, c.supervisor.rt, "supervisor");
  for (const auto& p : c.processes) {
    AddRt(&f, p.rt, p.name);
    if (IsProgram(p, "locomanip-sim")) f.has_simulator = true;
  }
  const std::string isolated = Variable(c, "require_isolated_cpus").value_or("false");
  f.require_isolated_cpus = isolated == "true" || isolated == "1" || isolated == "yes";
  GatherDds(&f, c);
  GatherCan(&f, c);
  return f;
}

}  // namespace locomanip::preflight

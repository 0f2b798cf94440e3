// fuzz_deployment_config: the supervisor's deployment loader (daemon/supervisor/deployment_config.hpp,
// ParseDeploymentConfig). Input: YAML text. Any input parses or throws config::ConfigError with a message (any
// std::exception under LOCOMANIP_FUZZ_STRICT_ERRORS=0). A parsed deployment also goes through
// AddRecorderProcess (what `locomanip run --record` does), which must keep it valid.
#include "daemon/supervisor/deployment_config.hpp"
#include "tests/fuzz/yaml_fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace locomanip;
  fuzz::ExpectParsesOrConfigError(data, size, [](const std::string& text) {
    daemon::DeploymentConfig d = daemon::ParseDeploymentConfig(text, "/fuzz/deployment.yaml");
    FUZZ_CHECK(d.processes.size() <= 15, "%zu processes accepted", d.processes.size());
    const size_t before = d.processes.size();
    try {
      daemon::AddRecorderProcess(&d, "/dev/null");
      FUZZ_CHECK(d.processes.size() == before + 1, "AddRecorderProcess added %zu processes",
                 d.processes.size() - before);
    } catch (const config::ConfigError&) {
      // "record" exists already or 15 processes: documented.
    }
  });
  return 0;
}

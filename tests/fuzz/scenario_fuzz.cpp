// fuzz_scenario: the simulator's scenario loader (tools/sim/scenario.hpp, ParseScenario). Input: YAML text.
// Any input parses or throws config::ConfigError with a message (any std::exception under
// LOCOMANIP_FUZZ_STRICT_ERRORS=0).
#include "tools/sim/scenario.hpp"
#include "tests/fuzz/yaml_fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace locomanip;
  fuzz::ExpectParsesOrConfigError(data, size, [](const std::string& text) {
    const sim::Scenario s = sim::ParseScenario(text, "/fuzz/scenario.yaml");
    (void)sim::ToString(s.terrain);
  });
  return 0;
}

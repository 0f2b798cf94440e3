// fuzz_world_spec: the world loader (config/world/world_spec.hpp, ParseWorld). Input: YAML text. Any input
// parses or throws config::ConfigError with a message (any std::exception under LOCOMANIP_FUZZ_STRICT_ERRORS=0).
#include "config/world/world_spec.hpp"
#include "tests/fuzz/yaml_fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace locomanip;
  fuzz::ExpectParsesOrConfigError(data, size, [](const std::string& text) {
    const config::WorldSpec w = config::ParseWorld(text, "/fuzz/world.yaml");
    (void)w.ideal();
    (void)config::ToString(w.compute.mode);
  });
  return 0;
}

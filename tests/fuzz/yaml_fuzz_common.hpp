// The YAML loaders' contract (config/loader/config_node.hpp): any text either parses or throws
// config::ConfigError naming the problem: any other std::exception is a failure (it escapes a caller that catches
// ConfigError only, e.g. the supervisor's configuration load). LOCOMANIP_FUZZ_STRICT_ERRORS=0 relaxes this to the
// weaker property "a std::exception subclass with a message", to fuzz past such a finding.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <typeinfo>

#include "config/loader/config_node.hpp"
#include "tests/fuzz/fuzz_common.hpp"

namespace locomanip::fuzz {

// Calls parse(text); returns true when it parsed. Aborts (a libFuzzer crash) on an exception that breaks
// the contract above. Anything not derived from std::exception propagates and terminates.
template <class F>
bool ExpectParsesOrConfigError(const uint8_t* data, size_t size, F&& parse) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    parse(text);
    return true;
  } catch (const config::ConfigError& e) {
    FUZZ_CHECK(std::strlen(e.what()) > 0, "ConfigError without a message");
  } catch (const std::exception& e) {
    FUZZ_CHECK(std::strlen(e.what()) > 0, "%s without a message", typeid(e).name());
    FUZZ_CHECK(!StrictErrors(), "not a config::ConfigError but %s: %s", typeid(e).name(), e.what());
  }
  return false;
}

}  // namespace locomanip::fuzz

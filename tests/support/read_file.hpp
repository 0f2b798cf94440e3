// The whole content of a file for the tests that check what a process wrote ("" when it cannot be read).
#pragma once

#include <fstream>
#include <iterator>
#include <string>

namespace locomanip::test {

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace locomanip::test

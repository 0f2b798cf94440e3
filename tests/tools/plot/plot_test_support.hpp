// Helpers of the plot tests: shell commands with captured output, files, the PNG signature, and a fake
// `matplotlib` package (PYTHONPATH) whose import fails, to exercise the "matplotlib unavailable" paths
// anywhere.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "read_file.hpp"
#include "shell_command.hpp"

namespace locomanip::plot::test {

using ::locomanip::test::ReadFile;

inline std::string BinDir() {
  return std::getenv("LOCOMANIP_BIN_DIR");
}
inline std::string TestDir() {
  return std::getenv("LOCOMANIP_TEST_DIR");
}
inline std::string Plot() {
  return BinDir() + "/locomanip-plot";
}

using ::locomanip::test::CommandResult;
using ::locomanip::test::RunShell;


// A fresh directory under the test directory, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) : path_(TestDir() + "/" + tag + "." + std::to_string(::getpid())) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string p = path_ + "/" + name;
    std::ofstream(p) << text;
    return p;
  }

 private:
  std::string path_;
};

// True if the file is a non-trivial PNG: the 8-byte signature, then the IHDR chunk.
inline ::testing::AssertionResult IsPng(const std::string& path) {
  const std::string data = ReadFile(path);
  if (data.size() < 1000) return ::testing::AssertionFailure() << path << ": " << data.size() << " bytes";
  if (data.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0)
    return ::testing::AssertionFailure() << path << ": no PNG signature";
  if (data.compare(12, 4, "IHDR") != 0) return ::testing::AssertionFailure() << path << ": no IHDR chunk";
  return ::testing::AssertionSuccess();
}

// PYTHONPATH=<dir> makes `import matplotlib` fail (a package whose __init__ raises ImportError).
inline std::string NoMatplotlibPythonPath(const TempDir& dir) {
  std::filesystem::create_directories(dir.path() + "/fake/matplotlib");
  dir.Write("fake/matplotlib/__init__.py", "raise ImportError('matplotlib hidden by the test')\n");
  return dir.path() + "/fake";
}

inline bool MatplotlibUsable() {
  return RunShell(Plot() + " --check").exit_code == 0;
}

}  // namespace locomanip::plot::test

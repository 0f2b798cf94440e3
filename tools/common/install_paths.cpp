#include "tools/common/install_paths.hpp"

#include <limits.h>
#include <unistd.h>

#include <filesystem>

namespace locomanip::tools {

std::string SelfDirectory() {
  char self[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return ".";
  return std::filesystem::path(std::string(self, static_cast<std::size_t>(n))).parent_path().string();
}

std::string FindDefaultConfig() {
  namespace fs = std::filesystem;
  for (const fs::path& p :
       {fs::path("config/sim.yaml"), fs::path(SelfDirectory()) / "../../config/sim.yaml",
        fs::path(LOCOMANIP_SOURCE_DIR) / "config/sim.yaml", fs::path("/etc/locomanip/sim.yaml")}) {
    if (fs::exists(p)) return fs::weakly_canonical(p).string();
  }
  return "config/sim.yaml";
}

}  // namespace locomanip::tools

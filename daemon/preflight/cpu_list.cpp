#include "daemon/preflight/cpu_list.hpp"

#include <cstdlib>
#include <sstream>

namespace locomanip::preflight {
namespace {

bool ParseNumber(const std::string& s, int* out) {
  if (s.empty() || s.size() > 5) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  *out = std::atoi(s.c_str());
  return true;
}

}  // namespace

std::optional<std::set<int>> ParseCpuList(const std::string& text) {
  std::set<int> cpus;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    const auto dash = item.find('-');
    int lo = 0, hi = 0;
    if (dash == std::string::npos) {
      if (!ParseNumber(item, &lo)) return std::nullopt;
      hi = lo;
    } else if (!ParseNumber(item.substr(0, dash), &lo) || !ParseNumber(item.substr(dash + 1), &hi) ||
               hi < lo) {
      return std::nullopt;
    }
    for (int c = lo; c <= hi; ++c) cpus.insert(c);
  }
  return cpus;
}

std::string FormatCpuList(const std::set<int>& cpus) {
  std::string out;
  for (auto it = cpus.begin(); it != cpus.end();) {
    const int lo = *it;
    int hi = lo;
    for (++it; it != cpus.end() && *it == hi + 1; ++it) hi = *it;
    out += (out.empty() ? "" : ",") + std::to_string(lo) + (hi > lo ? "-" + std::to_string(hi) : "");
  }
  return out;
}

}  // namespace locomanip::preflight

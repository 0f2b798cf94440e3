// The kernel's CPU list format ("0-3,8,10-11", "" for none), as in /sys/devices/system/cpu/{online,isolated}.
#pragma once

#include <optional>
#include <set>
#include <string>

namespace locomanip::preflight {

// nullopt when the text is not a CPU list.
std::optional<std::set<int>> ParseCpuList(const std::string& text);
// "0-1,3": ranges collapsed.
std::string FormatCpuList(const std::set<int>& cpus);

}  // namespace locomanip::preflight

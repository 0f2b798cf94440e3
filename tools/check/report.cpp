#include "tools/check/report.hpp"

#include <algorithm>
#include <sstream>

#include "tools/common/json_writer.hpp"

namespace locomanip::tools {

using preflight::Status;

int ExitCode(const preflight::Findings& findings) {
  bool problem = false, unknown = false;
  for (const auto& f : findings) {
    problem |= f.status == Status::kProblem;
    unknown |= f.status == Status::kCannotCheck;
  }
  return problem ? 1 : unknown ? 2 : 0;
}

std::string FindingsToJson(const preflight::Findings& findings) {
  const int code = ExitCode(findings);
  JsonWriter w;
  w.BeginObject().Field("ok", code == 0).Field("exit_code", code).Key("findings").BeginArray();
  for (const auto& f : findings) {
    w.BeginObject()
        .Field("check", f.check)
        .Field("status", preflight::ToString(f.status))
        .Field("critical", f.critical)
        .Field("detail", f.detail)
        .Field("fix", f.fix)
        .EndObject();
  }
  w.EndArray().EndObject();
  return w.str();
}

std::string FindingsToTable(const preflight::Findings& findings) {
  std::size_t check_width = 5;
  for (const auto& f : findings) check_width = std::max(check_width, f.check.size());
  std::ostringstream os;
  auto pad = [](const std::string& s, std::size_t n) {
    return s + std::string(n > s.size() ? n - s.size() : 0, ' ');
  };
  const std::size_t status_width = 14, critical_width = 8;
  const std::string indent(check_width + status_width + critical_width + 3, ' ');
  os << pad("check", check_width) << ' ' << pad("status", status_width) << ' ' << pad("", critical_width)
     << ' ' << "detail\n";
  for (const auto& f : findings) {
    os << pad(f.check, check_width) << ' ' << pad(preflight::ToString(f.status), status_width) << ' '
       << pad(f.critical ? "critical" : "", critical_width) << ' ' << f.detail << '\n';
    if (!f.fix.empty()) os << indent << "fix: " << f.fix << '\n';
  }
  const int code = ExitCode(findings);
  const char* verdict = code == 0 ? "ok" : "problems found";
  if (code == 2) verdict = "some checks could not be made";
  os << verdict << " (exit " << code << ")\n";
  return os.str();
}

}  // namespace locomanip::tools

// What `locomanip check` prints and returns.
//
// Exit code: 0 when no finding is a problem or cannot_check (warnings and not_applicable allowed); 1 when at
// least one is a problem; 2 when none is a problem but at least one could not be checked (the command itself
// also returns 2 on bad arguments).
//
// JSON (--json), one object:
//   {"ok": bool, "exit_code": N, "findings": [{"check", "status", "critical", "detail", "fix"}, ...]}
// with status one of ok | warning | problem | cannot_check | not_applicable, and ok == (exit_code == 0).
// The table: one row per finding (check, status, "critical" when it keeps the supervisor from arming,
// detail), the fix indented below it.
#pragma once

#include <string>

#include "daemon/preflight/finding.hpp"

namespace locomanip::tools {

int ExitCode(const preflight::Findings& findings);
std::string FindingsToJson(const preflight::Findings& findings);
std::string FindingsToTable(const preflight::Findings& findings);

}  // namespace locomanip::tools

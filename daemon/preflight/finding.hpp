// One result of a preflight check (`locomanip check`, and the supervisor at start-up): what was looked at,
// what was found, and how to fix it. Header-only so that any layer can carry findings without linking the
// checks.
#pragma once

#include <string>
#include <vector>

namespace locomanip::preflight {

enum class Status {
  kOk,             // as the deployment needs it
  kWarning,        // works, but not as well as it could (or a simulation deployment's real-time shortfall)
  kProblem,        // the deployment will not run as configured
  kCannotCheck,    // the check itself failed (a query refused, a file unreadable): nothing is known
  kNotApplicable,  // the deployment does not use what this check looks at (no SCHED_FIFO, no SocketCAN, ...)
};

inline const char* ToString(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kWarning:
      return "warning";
    case Status::kProblem:
      return "problem";
    case Status::kCannotCheck:
      return "cannot_check";
    case Status::kNotApplicable:
      return "not_applicable";
  }
  return "?";
}

struct Finding {
  std::string check;  // stable id: "rt.rtprio", "shm", "dds.interface", ... (daemon/preflight/README.md)
  Status status = Status::kOk;
  // A problem that keeps the supervisor from arming in this deployment's mode (criticality.hpp). Only ever
  // set on a problem: an operator reads it as "this blocks the robot".
  bool critical = false;
  std::string detail;  // what was found, with the numbers and names
  std::string fix;     // a concrete command or configuration key; empty when there is nothing to do
};

using Findings = std::vector<Finding>;

}  // namespace locomanip::preflight

// How the deployment's mode weighs the findings, in one place:
//  - in a simulation deployment a real-time shortfall (rt.*, cpu.online, cpu.isolated, cpu.governor) is a
//    warning, as its real-time settings themselves are (mode: simulation makes a failed RtSettings step a
//    warning, daemon/runtime/rt_setup.hpp);
//  - a problem is critical (the supervisor refuses to arm) when the check is critical in that mode:
//      always          config, shm, dds.lowcmd_writers (a second commander: the Go2 driver damps anyway)
//      production      rt.rtprio, rt.memlock, cpu.online, cpu.isolated (only a problem when required),
//                      dds.interface, dds.lowstate, can.interface
//      never           cpu.governor, clock.sync (slower or mis-stamped, not unsafe)
#pragma once

#include <string>

#include "daemon/preflight/finding.hpp"

namespace locomanip::preflight {

// Downgrades and marks `critical` for a deployment of that mode (production = mode: production).
void ApplyMode(Findings* findings, bool production);

// The first critical finding as an arm refusal's reason: "preflight <check>: <detail> (fix: <fix>)"; "" when
// none is critical.
std::string ArmBlocker(const Findings& findings);

}  // namespace locomanip::preflight

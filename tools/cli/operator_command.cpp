#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "ipc/estop_latch.hpp"
#include "ipc/latest_channel.hpp"
#include "ipc/mailbox.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/segment.hpp"
#include "tools/cli/commands.hpp"

namespace locomanip::tools {

namespace {

// The supervisor's answer to one request, within the timeout; prints it. 0 accepted, 1 refused, 2 no answer.
int AskSupervisor(const std::string& verb, const std::string& stack, ipc::OperatorCommand command,
                  double timeout_s) {
  ipc::OperatorRequest req{};
  req.command = command;
  const std::string who = "cli:" + std::to_string(::getpid());
  ipc::CopyText(req.who, who.c_str());
  ipc::Mailbox<ipc::OperatorRequest, ipc::OperatorReply> box(stack, "supervisor.requests");
  auto rep = box.Call(req, std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000)));
  if (!rep) {
    std::fprintf(stderr, "locomanip %s: the supervisor did not answer within %.0f ms\n", verb.c_str(),
                 timeout_s * 1000);
    return 2;
  }
  std::printf("%s: %s (mode %s)\n", rep->accepted ? "accepted" : "refused", rep->message,
              ipc::ToString(rep->mode));
  return rep->accepted ? 0 : 1;
}

}  // namespace

int OperatorCommand(const std::string& verb, std::vector<std::string> args) {
  CLI::App app{"locomanip " + verb + ": operator request to the supervisor"};
  std::string stack = ipc::DefaultStackName();
  const bool damp = verb == "damp", clear = verb == "clear";
  // damp: the supervisor gets 150 ms, so that the command returns within 200 ms whatever its state. A soft
  // damp asks it to settle first (SETTLING: the Go2 driver lowers the legs, then DAMPING); with no answer in
  // time it falls back to the latch. --now engages the latch at once (the drivers read it every cycle), then
  // tells the supervisor.
  double timeout_s = damp ? 0.15 : 2.0;
  bool now = false;
  app.add_option("--stack", stack, "stack name (env LOCOMANIP_STACK, default main)");
  if (damp)
    app.add_flag("--now", now,
                 "damp at once (the e-stop latch, which needs no supervisor) instead of settling first");
  app.add_option("--timeout", timeout_s, "seconds to wait for the supervisor's answer")
      ->capture_default_str();
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  bool has_supervisor = false, has_latch = false;
  for (const auto& c : ipc::ListChannels(stack)) {
    has_supervisor |= c == "supervisor.requests";
    has_latch |= c == "estop";
  }
  if (has_supervisor) {  // a crashed supervisor leaves its segments: ask only a live one
    try {
      has_supervisor = ipc::LatestReader<ipc::SupervisorStatus>(stack, "supervisor.status").WriterAlive();
    } catch (const ipc::Error&) {
      has_supervisor = false;
    }
  }
  if (!has_supervisor && !(has_latch && (damp || clear))) {
    std::fprintf(stderr, "locomanip %s: no running stack '%s' (no live supervisor)\n", verb.c_str(),
                 stack.c_str());
    return 2;
  }
  const ipc::OperatorCommand command = verb == "arm"      ? ipc::OperatorCommand::kArm
                                       : verb == "disarm" ? ipc::OperatorCommand::kDisarm
                                       : damp && now      ? ipc::OperatorCommand::kDampNow
                                       : damp             ? ipc::OperatorCommand::kDamp
                                                          : ipc::OperatorCommand::kClear;
  const auto engage_latch = [&] {
    ipc::EStopLatch(stack).Engage(ipc::EStopSource::kCli);
    std::printf("e-stop latch engaged: both drivers damp now; `locomanip clear` releases it\n");
  };
  try {
    if (damp && has_supervisor && !now) {
      // Soft: the supervisor settles, then damps. Anything but its acceptance engages the latch.
      const int answer = AskSupervisor(verb, stack, command, timeout_s);
      if (answer == 0) return 0;
      engage_latch();
      if (answer == 2)
        std::fprintf(stderr, "locomanip damp: the latch holds the drivers damped without the supervisor\n");
      return 0;
    }
    if (damp || clear) {
      // The path that needs no supervisor first (ipc/estop_latch.hpp).
      if (damp) {
        engage_latch();
      } else {
        ipc::EStopLatch latch(stack);
        const bool was = latch.engaged();
        latch.Release();
        if (was) std::printf("e-stop latch released\n");
      }
    }
    if (!has_supervisor) {
      std::fprintf(stderr, "locomanip %s: no supervisor on stack '%s': only the latch was %s\n", verb.c_str(),
                   stack.c_str(), damp ? "engaged" : "released");
      return damp ? 0 : 2;
    }
    const int answer = AskSupervisor(verb, stack, command, timeout_s);
    // The latch holds whatever the supervisor says: the e-stop has taken effect.
    if (damp && answer == 2) {
      std::fprintf(stderr, "locomanip damp: the latch holds the drivers damped without the supervisor\n");
      return 0;
    }
    return answer;
  } catch (const ipc::Error& e) {
    std::fprintf(stderr, "locomanip %s: %s\n", verb.c_str(), e.what());
    return 2;
  }
}

}  // namespace locomanip::tools

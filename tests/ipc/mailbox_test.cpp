#include "ipc/mailbox.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "ipc/messages/system.hpp"
#include "test_stack.hpp"

namespace locomanip::test {
namespace {

using Box = ipc::Mailbox<ipc::OperatorRequest, ipc::OperatorReply>;

TEST(Mailbox, ClientsInOtherProcessesGetTheServersAnswer) {
  TestStack stack;
  Box server(stack.name(), "requests");
  std::atomic<bool> stop{false};
  std::thread serve([&] {
    while (!stop) {
      server.WaitForRequest(5'000'000);
      server.Serve([](const ipc::OperatorRequest& r) {
        ipc::OperatorReply rep{};
        rep.accepted = 1;
        rep.mode = r.command == ipc::OperatorCommand::kDamp ? ipc::SafetyMode::kDamping : ipc::SafetyMode::kArmed;
        ipc::CopyText(rep.message, r.who);
        return rep;
      });
    }
  });
  constexpr int kClients = 4;
  pid_t pids[kClients];
  for (int i = 0; i < kClients; ++i) {
    pids[i] = fork();
    if (pids[i] == 0) {
      Box client(stack.name(), "requests");
      for (int k = 0; k < 50; ++k) {
        ipc::OperatorRequest req{};
        req.command = (k % 2) ? ipc::OperatorCommand::kDamp : ipc::OperatorCommand::kArm;
        ipc::CopyText(req.who, ("client" + std::to_string(i)).c_str());
        auto rep = client.Call(req, std::chrono::milliseconds(2000));
        if (!rep || rep->accepted != 1 || std::string(rep->message) != "client" + std::to_string(i)) _exit(1);
        if (rep->mode != ((k % 2) ? ipc::SafetyMode::kDamping : ipc::SafetyMode::kArmed)) _exit(2);
      }
      _exit(0);
    }
  }
  for (pid_t p : pids) {
    int status = 0;
    waitpid(p, &status, 0);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "client failed, status " << status;
  }
  stop = true;
  serve.join();
}

TEST(Mailbox, CallTimesOutWhenNoServerAnswersAndFreesItsSlot) {
  TestStack stack;
  Box client(stack.name(), "requests");
  ipc::OperatorRequest req{};
  ASSERT_EQ(client.FreeSlots(), ipc::kMailboxSlots);
  for (uint32_t i = 0; i < ipc::kMailboxSlots + 2; ++i) {
    EXPECT_FALSE(client.Call(req, std::chrono::milliseconds(5)).has_value());
    // Taken back, not left posted or claimed: more calls than slots would otherwise run out of them.
    EXPECT_EQ(client.FreeSlots(), ipc::kMailboxSlots) << "after call " << i;
  }
  Box server(stack.name(), "requests");
  EXPECT_EQ(server.Serve([](const ipc::OperatorRequest&) { return ipc::OperatorReply{}; }), 0)
      << "a timed-out call left its request posted";
}

// The e-stop's hang (issue #19): a server that has claimed the request and then stops (SIGSTOP, a handler
// that blocks) held the client for ever. Now the call returns at its timeout, and the server frees the
// abandoned slot when it finally answers. Behaviour, not speed: the bound checked is ten times the timeout.
TEST(Mailbox, ACallReturnsAtItsTimeoutEvenWhenTheServerHoldsTheRequestAndTheSlotComesBack) {
  TestStack stack;
  Box server(stack.name(), "requests");
  Box client(stack.name(), "requests");
  std::atomic<bool> in_handler{false}, release{false};
  std::thread t([&] {
    while (server.Serve([&](const ipc::OperatorRequest&) {
      in_handler = true;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // "stopped"
      return ipc::OperatorReply{};
    }) == 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  const auto start = std::chrono::steady_clock::now();
  const auto rep = client.Call(ipc::OperatorRequest{}, std::chrono::milliseconds(100));
  const double waited_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  EXPECT_FALSE(rep.has_value());
  EXPECT_TRUE(in_handler.load()) << "the server had claimed the request";
  EXPECT_LT(waited_ms, 1000.0);
  std::printf("[ result   ] a call the server holds returned after %.1f ms (timeout 100 ms)\n", waited_ms);
  EXPECT_EQ(client.FreeSlots(), ipc::kMailboxSlots - 1) << "the server still holds it";
  release = true;
  t.join();
  EXPECT_EQ(client.FreeSlots(), ipc::kMailboxSlots) << "the abandoned slot was not freed after the answer";
  // And the mailbox works as before.
  std::thread u([&] {
    for (int i = 0; i < 500 && server.Serve([](const ipc::OperatorRequest&) {
           ipc::OperatorReply r{};
           r.accepted = 1;
           return r;
         }) == 0;
         ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  const auto again = client.Call(ipc::OperatorRequest{}, std::chrono::milliseconds(1000));
  u.join();
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->accepted, 1u);
}

TEST(Mailbox, SlotsOfKilledClientsAreFreedByTheServer) {
  TestStack stack;
  Box server(stack.name(), "requests");
  for (uint32_t i = 0; i < ipc::kMailboxSlots; ++i) {
    pid_t p = fork();
    if (p == 0) {
      Box client(stack.name(), "requests");
      ipc::OperatorRequest req{};
      client.Call(req, std::chrono::hours(1));  // killed while waiting
      _exit(0);
    }
    usleep(20000);
    kill(p, SIGKILL);
    waitpid(p, nullptr, 0);
  }
  // The posted requests of dead clients are answered into the void and their slots freed; then a live client
  // gets through.
  server.Serve([](const ipc::OperatorRequest&) { return ipc::OperatorReply{}; });
  server.Serve([](const ipc::OperatorRequest&) { return ipc::OperatorReply{}; });
  std::thread t([&] {
    for (int i = 0; i < 200; ++i) {
      server.Serve([](const ipc::OperatorRequest&) {
        ipc::OperatorReply r{};
        r.accepted = 1;
        return r;
      });
      usleep(1000);
    }
  });
  Box client(stack.name(), "requests");
  auto rep = client.Call(ipc::OperatorRequest{}, std::chrono::milliseconds(150));
  t.join();
  ASSERT_TRUE(rep.has_value());
  EXPECT_EQ(rep->accepted, 1u);
}

}  // namespace
}  // namespace locomanip::test

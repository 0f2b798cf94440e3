// Test helper for record_mcap_reference_test: publishes seeded random messages of every message type that has
// a field table (record/layouts_*.cpp), each on a channel of its own — `typed.<Type>` latest-value channels
// and a `typed.LogEvent` ring as well — so that a recording and a black-box dump of the stack hold every
// schema we write, with every field filled: any bits for integers, text of any byte but NUL (up to a random
// NUL or to the end of the array), finite floats, and now and then NaN or ±Inf (written as null).
//   mcap_reference_publisher STACK ROUNDS PAUSE_MS
// Publishes ROUNDS messages per channel (0: until SIGTERM or SIGINT), pausing PAUSE_MS between rounds, then
// exits 0. Exits 3 naming the type when a field table has no channel here (a new message type must be added
// to Publishers()).
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "ipc/latest_channel.hpp"
#include "ipc/messages/estimate.hpp"
#include "ipc/messages/plan.hpp"
#include "ipc/messages/robot.hpp"
#include "ipc/messages/system.hpp"
#include "ipc/ring_channel.hpp"
#include "record/message_layout.hpp"

namespace {

using namespace locomanip;

volatile sig_atomic_t g_stop = 0;
void OnStop(int) {
  g_stop = 1;
}
using record::FieldDesc;
using record::FieldKind;
using record::StructLayout;

int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

template <class F>
F RandomFloat(std::mt19937_64& rng) {
  switch (rng() % 16) {
    case 0:
      return std::numeric_limits<F>::quiet_NaN();
    case 1:
      return (rng() & 1) ? std::numeric_limits<F>::infinity() : -std::numeric_limits<F>::infinity();
    case 2:
      return std::numeric_limits<F>::denorm_min();
    case 3:
      return (rng() & 1) ? std::numeric_limits<F>::max() : std::numeric_limits<F>::lowest();
    default:
      return static_cast<F>(std::ldexp(static_cast<double>(static_cast<int64_t>(rng() >> 11)) * 1e-3,
                                       static_cast<int>(rng() % 60) - 30));
  }
}

void Fill(const StructLayout& s, unsigned char* base, std::mt19937_64& rng) {
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      for (uint32_t t = 0; t < f.elements() / len; ++t) {
        const uint32_t n = static_cast<uint32_t>(rng() % (len + 1));  // len: no NUL at all
        for (uint32_t k = 0; k < len; ++k)
          p[t * len + k] = k < n ? static_cast<unsigned char>(1 + rng() % 255) : 0;
      }
      continue;
    }
    for (uint32_t e = 0; e < f.elements(); ++e) {
      unsigned char* q = p + e * f.elem_size;
      if (f.kind == FieldKind::kStruct) {
        Fill(*f.sub, q, rng);
      } else if (f.kind == FieldKind::kF32) {
        const float v = RandomFloat<float>(rng);
        std::memcpy(q, &v, sizeof(v));
      } else if (f.kind == FieldKind::kF64) {
        const double v = RandomFloat<double>(rng);
        std::memcpy(q, &v, sizeof(v));
      } else {
        const uint64_t v = (rng() % 8 == 0) ? ~uint64_t{0} : rng();  // extremes too: all bits set
        std::memcpy(q, &v, f.elem_size);
      }
    }
  }
}

template <class T>
T RandomMessage(std::mt19937_64& rng) {
  T m{};
  Fill(*record::FindMessageLayout(T::kTypeName)->layout, reinterpret_cast<unsigned char*>(&m), rng);
  return m;
}

// One channel per type: publishes one random message per call.
struct Publisher {
  std::string type_name;
  std::function<void(std::mt19937_64&)> publish;
};

// "typed.Go2State" for locomanip.Go2State.
std::string ChannelOf(const std::string& type_name) {
  return "typed." + type_name.substr(type_name.rfind('.') + 1);
}

template <class T>
Publisher Latest(const std::string& stack) {
  auto w = std::make_shared<ipc::LatestWriter<T>>(stack, ChannelOf(T::kTypeName));
  return {T::kTypeName, [w](std::mt19937_64& rng) {
            T m = RandomMessage<T>(rng);
            w->Publish(m, MonotonicNs());
          }};
}

Publisher Ring(const std::string& stack) {
  auto w = std::make_shared<ipc::RingWriter<ipc::LogEvent>>(stack, ChannelOf(ipc::LogEvent::kTypeName), 64);
  return {ipc::LogEvent::kTypeName, [w](std::mt19937_64& rng) {
            ipc::LogEvent e = RandomMessage<ipc::LogEvent>(rng);
            w->Push(e, MonotonicNs());
          }};
}

std::vector<Publisher> Publishers(const std::string& stack) {
  return {Latest<ipc::ProcessHealth>(stack),
          Latest<ipc::SupervisorStatus>(stack),
          Latest<ipc::OperatorRequest>(stack),
          Latest<ipc::OperatorReply>(stack),
          Ring(stack),
          Latest<ipc::SupervisedProcesses>(stack),
          Latest<ipc::Go2State>(stack),
          Latest<ipc::Go2Command>(stack),
          Latest<ipc::ArmState>(stack),
          Latest<ipc::ArmCommand>(stack),
          Latest<ipc::SimTruth>(stack),
          Latest<ipc::BaseEstimate>(stack),
          Latest<ipc::NmpcPlan>(stack),
          Latest<ipc::Reference>(stack)};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: mcap_reference_publisher STACK ROUNDS PAUSE_MS\n");
    return 2;
  }
  const std::string stack = argv[1];
  const int rounds = std::atoi(argv[2]);
  const int pause_ms = std::atoi(argv[3]);
  std::vector<Publisher> publishers = Publishers(stack);
  std::set<std::string> covered;
  for (const Publisher& p : publishers) covered.insert(p.type_name);
  for (const record::MessageLayout* m : record::AllMessageLayouts()) {
    if (covered.count(m->type_name) == 0) {
      std::fprintf(stderr, "mcap_reference_publisher: no channel for %s: add it to Publishers()\n",
                   m->type_name);
      return 3;
    }
  }
  ::signal(SIGTERM, OnStop);
  ::signal(SIGINT, OnStop);
  std::mt19937_64 rng(20261224);
  for (int r = 0; (rounds == 0 || r < rounds) && g_stop == 0; ++r) {
    for (Publisher& p : publishers) p.publish(rng);
    if (pause_ms > 0) ::usleep(static_cast<useconds_t>(pause_ms) * 1000);
  }
  return 0;
}

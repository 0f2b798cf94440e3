// locomanip-bench-json-codec: the recorder's per-message JSON encoding (record/message_codec.cpp, written by
// hand from the field tables) against the same encoding through nlohmann-json (build an ordered_json from the
// field table, dump it), in the same run, on every recorded message type. Prints per type and over all types
// the median, p99 and max time per message, the heap allocations per message and the bytes written, and the
// ratio nlohmann / hand-written. Decides whether the recorder's hot path keeps its hand-written encoder
// (record/README.md, "JSON: one library").
//
//   locomanip-bench-json-codec [--messages N] [--rounds R]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "record/json.hpp"
#include "record/message_codec.hpp"
#include "record/message_layout.hpp"

namespace {
std::atomic<uint64_t> g_allocations{0};
}  // namespace

// Counts the heap allocations of each encoder (noinline: GCC would otherwise pair the inlined malloc and free
// with new and delete and warn of a mismatch).
[[gnu::noinline]] void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace locomanip::record {
namespace {

// Seeded values as a running stack has them: small finite floats, small counters, short ASCII text.
void Fill(const StructLayout& s, unsigned char* base, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-10.0, 10.0);
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      for (uint32_t t = 0; t < f.elements() / len; ++t) {
        const uint32_t n = static_cast<uint32_t>(rng() % std::min<uint32_t>(len, 24));
        for (uint32_t k = 0; k < len; ++k)
          p[t * len + k] = k < n ? static_cast<unsigned char>('a' + rng() % 26) : 0;
      }
      continue;
    }
    for (uint32_t e = 0; e < f.elements(); ++e) {
      unsigned char* q = p + e * f.elem_size;
      if (f.kind == FieldKind::kStruct) {
        Fill(*f.sub, q, rng);
      } else if (f.kind == FieldKind::kF32) {
        const float v = static_cast<float>(value(rng));
        std::memcpy(q, &v, 4);
      } else if (f.kind == FieldKind::kF64) {
        const double v = value(rng);
        std::memcpy(q, &v, 8);
      } else {
        const uint64_t v = rng() % 100000;
        std::memcpy(q, &v, f.elem_size);
      }
    }
  }
}

// ---- the same encoding through nlohmann-json --------------------------------------------------------------

template <class T>
T Load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

Json StructTree(const StructLayout& s, const unsigned char* base);

Json ElementTree(const FieldDesc& f, const unsigned char* p) {
  switch (f.kind) {
    case FieldKind::kU8:
      return Load<uint8_t>(p);
    case FieldKind::kU16:
      return Load<uint16_t>(p);
    case FieldKind::kU32:
      return Load<uint32_t>(p);
    case FieldKind::kU64:
      return Load<uint64_t>(p);
    case FieldKind::kI8:
      return Load<int8_t>(p);
    case FieldKind::kI16:
      return Load<int16_t>(p);
    case FieldKind::kI32:
      return Load<int32_t>(p);
    case FieldKind::kI64:
      return Load<int64_t>(p);
    case FieldKind::kF32:
      return static_cast<double>(Load<float>(p));  // json stores a double: 0.1f → 0.10000000149…
    case FieldKind::kF64:
      return Load<double>(p);
    case FieldKind::kChar:
      return static_cast<int>(Load<char>(p));
    case FieldKind::kStruct:
      return StructTree(*f.sub, p);
  }
  return nullptr;
}

Json ArrayTree(const FieldDesc& f, uint32_t d, const unsigned char* q) {
  Json a = Json::array();
  uint32_t stride = f.elem_size;
  for (uint32_t k = d + 1; k < f.rank; ++k) stride *= f.dims[k];
  for (uint32_t i = 0; i < f.dims[d]; ++i)
    a.push_back(d + 1 == f.rank ? ElementTree(f, q + i * f.elem_size) : ArrayTree(f, d + 1, q + i * stride));
  return a;
}

Json StructTree(const StructLayout& s, const unsigned char* base) {
  Json o = Json::object();
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    const unsigned char* p = base + f.offset;
    if (f.kind == FieldKind::kChar) {
      const uint32_t len = f.rank > 0 ? f.dims[f.rank - 1] : 1;
      const uint32_t texts = f.elements() / len;
      Json t = Json::array();
      for (uint32_t k = 0; k < texts; ++k) {
        const char* txt = reinterpret_cast<const char*>(p + k * len);
        t.push_back(std::string(txt, strnlen(txt, len)));
      }
      o[f.name] = f.rank > 1 ? std::move(t) : std::move(t[0]);
    } else {
      o[f.name] = f.rank == 0 ? ElementTree(f, p) : ArrayTree(f, 0, p);
    }
  }
  return o;
}

// ---- measurement
// -------------------------------------------------------------------------------------------

struct Stats {
  double median_us = 0, p99_us = 0, max_us = 0, allocs = 0, bytes = 0;
};

Stats Summarize(std::vector<double> us, uint64_t allocs, uint64_t bytes) {
  Stats s;
  std::sort(us.begin(), us.end());
  s.median_us = us[us.size() / 2];
  s.p99_us = us[std::min(us.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * us.size())) - 1)];
  s.max_us = us.back();
  s.allocs = static_cast<double>(allocs) / us.size();
  s.bytes = static_cast<double>(bytes) / us.size();
  return s;
}

template <class Encode>
Stats Measure(const std::vector<std::string>& messages, int rounds, Encode encode) {
  std::vector<double> us;
  us.reserve(messages.size() * rounds);
  uint64_t allocs = 0, bytes = 0;
  std::string out;
  out.reserve(1 << 16);
  for (int r = 0; r < rounds; ++r)
    for (const auto& m : messages) {
      const uint64_t a0 = g_allocations.load(std::memory_order_relaxed);
      const auto t0 = std::chrono::steady_clock::now();
      encode(m.data(), &out);
      const auto t1 = std::chrono::steady_clock::now();
      allocs += g_allocations.load(std::memory_order_relaxed) - a0;
      bytes += out.size();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
  return Summarize(std::move(us), allocs, bytes);
}

void Row(const char* type, const char* impl, const Stats& s) {
  std::printf("%-28s %-12s %9.2f %9.2f %9.2f %8.1f %8.0f\n", type, impl, s.median_us, s.p99_us, s.max_us,
              s.allocs, s.bytes);
}

int Main(int argc, char** argv) {
  int messages = 200, rounds = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--messages") == 0)
      messages = std::atoi(argv[i + 1]);
    else if (std::strcmp(argv[i], "--rounds") == 0)
      rounds = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: locomanip-bench-json-codec [--messages N] [--rounds R]\n");
      return 2;
    }
  }
  if (messages < 1 || rounds < 1) {
    std::fprintf(stderr, "locomanip-bench-json-codec: --messages and --rounds must be at least 1\n");
    return 2;
  }
  std::printf(
      "%d messages x %d rounds per type; times in us per message, allocations and bytes per message\n",
      messages, rounds);
  std::printf("%-28s %-12s %9s %9s %9s %8s %8s\n", "type", "encoder", "median", "p99", "max", "allocs",
              "bytes");
  std::mt19937_64 rng(7);
  std::vector<double> ratio_median, ratio_p99;
  for (const MessageLayout* m : AllMessageLayouts()) {
    std::vector<std::string> bytes(static_cast<std::size_t>(messages), std::string(m->size, '\0'));
    for (auto& b : bytes) Fill(*m->layout, reinterpret_cast<unsigned char*>(b.data()), rng);
    const Stats hand = Measure(bytes, rounds, [m](const char* b, std::string* out) {
      out->clear();
      EncodeJson(*m, b, out);
    });
    const Stats lib = Measure(bytes, rounds, [m](const char* b, std::string* out) {
      *out = DumpJson(StructTree(*m->layout, reinterpret_cast<const unsigned char*>(b)));
    });
    Row(m->type_name, "hand", hand);
    Row("", "nlohmann", lib);
    std::printf("%-28s %-12s %8.1fx %8.1fx %8.1fx\n", "", "ratio", lib.median_us / hand.median_us,
                lib.p99_us / hand.p99_us, lib.max_us / hand.max_us);
    ratio_median.push_back(lib.median_us / hand.median_us);
    ratio_p99.push_back(lib.p99_us / hand.p99_us);
  }
  std::sort(ratio_median.begin(), ratio_median.end());
  std::sort(ratio_p99.begin(), ratio_p99.end());
  std::printf(
      "ratio nlohmann / hand over the %zu types: median of the medians %.1fx (%.1fx .. %.1fx), "
      "median of the p99s %.1fx\n",
      ratio_median.size(), ratio_median[ratio_median.size() / 2], ratio_median.front(), ratio_median.back(),
      ratio_p99[ratio_p99.size() / 2]);
  return 0;
}

}  // namespace
}  // namespace locomanip::record

int main(int argc, char** argv) {
  return locomanip::record::Main(argc, argv);
}

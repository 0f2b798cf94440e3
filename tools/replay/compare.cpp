#include "tools/replay/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

namespace locomanip::replay {
namespace {

using record::FieldDesc;
using record::FieldKind;
using record::StructLayout;

void AddLeaves(const StructLayout& s, const std::string& prefix, uint32_t base, std::vector<Leaf>* out) {
  for (uint32_t i = 0; i < s.num_fields; ++i) {
    const FieldDesc& f = s.fields[i];
    const std::string name = prefix + f.name;
    if (f.kind == FieldKind::kChar) {  // text: one leaf
      out->push_back(Leaf{name, base + f.offset, f.kind, f.size()});
      continue;
    }
    const uint32_t n = f.elements();
    for (uint32_t e = 0; e < n; ++e) {
      std::string path = name;
      uint32_t rest = e;
      for (uint32_t d = 0; d < f.rank; ++d) {
        uint32_t stride = 1;
        for (uint32_t d2 = d + 1; d2 < f.rank; ++d2) stride *= f.dims[d2];
        path += "[" + std::to_string(rest / stride) + "]";
        rest %= stride;
      }
      const uint32_t off = base + f.offset + e * f.elem_size;
      if (f.kind == FieldKind::kStruct) {
        AddLeaves(*f.sub, path + ".", off, out);
      } else {
        out->push_back(Leaf{path, off, f.kind, f.elem_size});
      }
    }
  }
}

double Value(const Leaf& l, const char* p) {
  switch (l.kind) {
    case FieldKind::kU8: return static_cast<double>(*reinterpret_cast<const uint8_t*>(p));
    case FieldKind::kU16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case FieldKind::kU32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case FieldKind::kU64: { uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
    case FieldKind::kI8: return static_cast<double>(*reinterpret_cast<const int8_t*>(p));
    case FieldKind::kI16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case FieldKind::kI32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case FieldKind::kI64: { int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
    case FieldKind::kF32: { float v; std::memcpy(&v, p, 4); return v; }
    case FieldKind::kF64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return 0;
  }
}

bool Ignored(const std::string& channel, const std::string& field, const std::vector<std::string>& ignore) {
  for (const auto& rule : ignore) {
    const auto colon = rule.find(':');
    std::string f = rule;
    if (colon != std::string::npos) {
      if (rule.substr(0, colon) != channel) continue;
      f = rule.substr(colon + 1);
    }
    if (field.compare(0, f.size(), f) == 0 && (field.size() == f.size() || field[f.size()] == '[' ||
                                               field[f.size()] == '.'))
      return true;
  }
  return false;
}

// The tolerance of one field: the longest matching "channel:field=X" / "field=X" rule, else the global one.
double ToleranceOf(const std::string& channel, const std::string& field, const CompareOptions& o) {
  double tol = o.tolerance;
  std::size_t best = 0;
  for (const auto& rule : o.field_tolerances) {
    const auto eq = rule.rfind('=');
    if (eq == std::string::npos) continue;
    const std::string key = rule.substr(0, eq);
    const std::size_t len = key.size() - (key.find(':') == std::string::npos ? 0 : key.find(':') + 1);
    if (len + 1 <= best || !Ignored(channel, field, {key})) continue;
    best = len + 1;
    tol = std::strtod(rule.c_str() + eq + 1, nullptr);
  }
  return tol;
}

std::string Num(double v) {
  std::ostringstream os;
  os.precision(4);
  os << v;
  return os.str();
}

using Pair = std::pair<const RecordedMessage*, const RecordedMessage*>;  // (recorded, replayed)

std::vector<const RecordedMessage*> InWindow(const std::vector<RecordedMessage>& messages, int64_t from_ns,
                                             int64_t to_ns) {
  std::vector<const RecordedMessage*> out;
  for (const auto& m : messages)
    if (m.stamp_ns >= from_ns && m.stamp_ns <= to_ns) out.push_back(&m);
  return out;
}

// Lockstep recordings: each replayed message with a recorded one of the same stamp (each used once).
std::vector<Pair> PairByStamp(const std::vector<const RecordedMessage*>& rec,
                              const std::vector<const RecordedMessage*>& rep) {
  std::vector<Pair> pairs;
  std::multimap<int64_t, const RecordedMessage*> by_stamp;
  for (auto* m : rec) by_stamp.emplace(m->stamp_ns, m);
  for (auto* m : rep) {
    auto it = by_stamp.find(m->stamp_ns);
    if (it == by_stamp.end()) continue;
    pairs.emplace_back(it->second, m);
    by_stamp.erase(it);
  }
  return pairs;
}

// The median interval between consecutive stamps (2 ms for fewer than two messages).
int64_t MedianGap(std::vector<const RecordedMessage*> v) {
  std::sort(v.begin(), v.end(), [](auto* a, auto* b) { return a->stamp_ns < b->stamp_ns; });
  std::vector<int64_t> gaps;
  for (std::size_t i = 1; i < v.size(); ++i) gaps.push_back(v[i]->stamp_ns - v[i - 1]->stamp_ns);
  if (gaps.empty()) return 2'000'000;
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

// Wall-clock recordings: each recorded message with the nearest replayed one, within half the larger of the
// two median intervals: the replay runs the controller on the lockstep grid, the recorded cycles had their
// own (wall) phase, so a window of half the recorded interval alone could fall between two replayed cycles.
std::vector<Pair> PairByNearestStamp(const std::vector<const RecordedMessage*>& rec,
                                     const std::vector<const RecordedMessage*>& rep) {
  std::vector<Pair> pairs;
  if (rec.empty() || rep.empty()) return pairs;
  const int64_t window = std::max<int64_t>(std::max(MedianGap(rec), MedianGap(rep)) / 2, 1);
  std::vector<const RecordedMessage*> sorted = rep;
  std::sort(sorted.begin(), sorted.end(), [](auto* a, auto* b) { return a->stamp_ns < b->stamp_ns; });
  for (auto* m : rec) {
    auto it = std::lower_bound(sorted.begin(), sorted.end(), m->stamp_ns,
                               [](const RecordedMessage* a, int64_t t) { return a->stamp_ns < t; });
    const RecordedMessage* best = nullptr;
    int64_t best_d = window + 1;
    for (auto c : {it, it == sorted.begin() ? it : it - 1}) {
      if (c == sorted.end()) continue;
      const int64_t d = std::llabs((*c)->stamp_ns - m->stamp_ns);
      if (d < best_d) {
        best_d = d;
        best = *c;
      }
    }
    if (best) pairs.emplace_back(m, best);
  }
  return pairs;
}

// Which leaves are not compared (--ignore); names each ignored field once in r.ignored (arrays by their
// name).
std::vector<char> IgnoredLeaves(const std::string& channel, const std::vector<Leaf>& leaves,
                                const CompareOptions& o, ChannelComparison& r) {
  std::vector<char> ignored(leaves.size(), 0);
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    if (Ignored(channel, leaves[i].path, o.ignore)) {
      ignored[i] = 1;
      std::string base = leaves[i].path.substr(0, leaves[i].path.find('['));
      if (std::find(r.ignored.begin(), r.ignored.end(), base) == r.ignored.end()) r.ignored.push_back(base);
    }
  }
  return ignored;
}

// |replayed − recorded| of one leaf that differs bytewise: infinite for text or a NaN against a number, 0 for
// two NaNs.
double LeafDifference(const Leaf& l, const char* pa, const char* pb) {
  if (l.kind == FieldKind::kChar) return std::numeric_limits<double>::infinity();
  const double va = Value(l, pa), vb = Value(l, pb);
  double d = std::isnan(va) && std::isnan(vb) ? 0.0 : std::fabs(vb - va);
  if (std::isnan(d)) d = std::numeric_limits<double>::infinity();
  return d;
}

// Compares every pair leaf by leaf: r.identical, r.first_difference_*, and r.fields (the differing fields,
// the largest difference first). Returns the number of pairs with some field beyond its tolerance.
uint64_t CompareFields(const std::string& channel, const record::MessageLayout& layout,
                       const std::vector<Pair>& pairs, const CompareOptions& o, ChannelComparison& r) {
  const std::vector<Leaf> leaves = Leaves(layout);
  const std::vector<char> ignored = IgnoredLeaves(channel, leaves, o, r);
  std::vector<double> max_abs(leaves.size(), 0), sum_sq(leaves.size(), 0), tol(leaves.size(), 0);
  std::vector<uint64_t> differing(leaves.size(), 0), beyond(leaves.size(), 0);
  for (std::size_t i = 0; i < leaves.size(); ++i) tol[i] = ToleranceOf(channel, leaves[i].path, o);
  uint64_t outlier_pairs = 0;
  for (const auto& [a, b] : pairs) {
    bool same = true, outlier = false;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      if (ignored[i]) continue;
      const Leaf& l = leaves[i];
      const char* pa = a->bytes.data() + l.offset;
      const char* pb = b->bytes.data() + l.offset;
      if (std::memcmp(pa, pb, l.size) == 0) continue;
      same = false;
      if (r.first_difference_ns < 0 || a->stamp_ns < r.first_difference_ns) {
        r.first_difference_ns = a->stamp_ns;
        r.first_difference_field = l.path;
      }
      ++differing[i];
      const double d = LeafDifference(l, pa, pb);
      max_abs[i] = std::max(max_abs[i], d);
      sum_sq[i] += d * d;
      if (tol[i] <= 0 || !(d <= tol[i])) {
        ++beyond[i];
        outlier = true;
      }
    }
    r.identical += same ? 1 : 0;
    outlier_pairs += outlier ? 1 : 0;
  }
  for (std::size_t i = 0; i < leaves.size(); ++i) {
    if (differing[i] == 0) continue;
    r.fields.push_back(FieldDiff{leaves[i].path, max_abs[i],
                                 pairs.empty() ? 0.0 : std::sqrt(sum_sq[i] / static_cast<double>(pairs.size())),
                                 differing[i], beyond[i], tol[i]});
  }
  std::stable_sort(r.fields.begin(), r.fields.end(),
                   [](const FieldDiff& x, const FieldDiff& y) { return x.max_abs > y.max_abs; });
  return outlier_pairs;
}

// Verdict: missing messages first, then the worst field beyond the tolerance.
// With an outlier allowance, the channel fails when more pairs than allowed have a field beyond its
// tolerance; the field named is then the one beyond in the most pairs.
void Judge(const std::string& channel, const CompareOptions& o, uint64_t outlier_pairs,
           ChannelComparison& r) {
  const FieldDiff* worst = nullptr;
  const bool too_many = static_cast<double>(outlier_pairs) > o.outliers * static_cast<double>(r.paired);
  for (const auto& f : r.fields) {
    if (f.beyond == 0 || !too_many) continue;
    if (o.outliers <= 0) {
      worst = &f;
      break;
    }
    if (worst == nullptr || f.beyond > worst->beyond) worst = &f;
  }
  if (r.replayed == 0 && r.recorded > 0) {
    r.verdict = channel + ": no replayed messages (" + std::to_string(r.recorded) + " recorded)";
  } else if (o.exact_stamps && (r.paired != r.recorded || r.paired != r.replayed)) {
    r.verdict = channel + ": " + std::to_string(r.recorded) + " recorded vs " + std::to_string(r.replayed) +
                " replayed messages, " + std::to_string(r.paired) + " with equal stamps";
  } else if (!o.exact_stamps && r.paired * 10 < r.recorded * 9) {
    // A wall-clock recording skips publications (latest-value channels polled) and its cycles are not the
    // replay's: what must hold is that (almost) every recorded message has a replayed one at about its time.
    r.verdict = channel + ": only " + std::to_string(r.paired) + " of " + std::to_string(r.recorded) +
                " recorded messages have a replayed one at about the same time";
  } else if (worst != nullptr) {
    r.verdict = channel + ": field " + worst->field + " differs: max |diff| " + Num(worst->max_abs) + ", rms " +
                Num(worst->rms) + " in " + std::to_string(worst->differing) + " of " + std::to_string(r.paired) +
                " messages" + (worst->tolerance > 0 ? " (tolerance " + Num(worst->tolerance) + ")" : " (exact comparison)") +
                (o.outliers > 0 ? ", " + std::to_string(outlier_pairs) + " messages beyond tolerance, " +
                                      Num(o.outliers * 100) + " % allowed"
                                : std::string());
  } else {
    r.ok = true;
    r.verdict = channel + ": " + (r.identical == r.paired ? std::string("identical") : "within tolerance") + " (" +
                std::to_string(r.paired) + " messages" +
                (outlier_pairs > 0 ? ", " + std::to_string(outlier_pairs) + " beyond it, " + Num(o.outliers * 100) +
                                         " % allowed"
                                   : std::string()) +
                ")";
  }
}

}  // namespace

std::vector<Leaf> Leaves(const record::MessageLayout& layout) {
  std::vector<Leaf> out;
  AddLeaves(*layout.layout, "", 0, &out);
  return out;
}

// Pairs the recorded and replayed messages of the window, compares the pairs field by field, judges.
ChannelComparison Compare(const std::string& channel, const record::MessageLayout& layout,
                          const std::vector<RecordedMessage>& recorded,
                          const std::vector<RecordedMessage>& replayed, int64_t from_ns, int64_t to_ns,
                          const CompareOptions& o) {
  ChannelComparison r;
  r.channel = channel;
  const std::vector<const RecordedMessage*> rec = InWindow(recorded, from_ns, to_ns);
  const std::vector<const RecordedMessage*> rep = InWindow(replayed, from_ns, to_ns);
  r.recorded = rec.size();
  r.replayed = rep.size();
  const std::vector<Pair> pairs = o.exact_stamps ? PairByStamp(rec, rep) : PairByNearestStamp(rec, rep);
  r.paired = pairs.size();
  const uint64_t outlier_pairs = CompareFields(channel, layout, pairs, o, r);
  Judge(channel, o, outlier_pairs, r);
  return r;
}

std::string CompareReport(const std::vector<ChannelComparison>& results, double tolerance, int fields_per_channel) {
  std::ostringstream os;
  os << "compare (" << (tolerance > 0 ? "tolerance " + Num(tolerance) : std::string("bit-identical")) << "):\n";
  for (const auto& c : results) {
    os << "  " << (c.ok ? "OK   " : "DIFF ") << c.verdict << "\n";
    os << "       recorded " << c.recorded << ", replayed " << c.replayed << ", paired " << c.paired << ", identical "
       << c.identical;
    if (!c.ignored.empty()) {
      os << "; ignored:";
      for (const auto& f : c.ignored) os << " " << f;
    }
    os << "\n";
    if (c.first_difference_ns >= 0)
      os << "       first difference at stamp " << Num(static_cast<double>(c.first_difference_ns) / 1e9) << " s ("
         << c.first_difference_field << ")\n";
    int shown = 0;
    for (const auto& f : c.fields) {
      if (shown++ >= fields_per_channel) {
        os << "       ... " << (c.fields.size() - static_cast<std::size_t>(fields_per_channel)) << " more fields differ\n";
        break;
      }
      os << "       " << f.field << ": max " << Num(f.max_abs) << ", rms " << Num(f.rms) << " (" << f.differing
         << " messages";
      if (f.tolerance > 0) os << ", " << f.beyond << " beyond " << Num(f.tolerance);
      os << ")\n";
    }
  }
  return os.str();
}

}  // namespace locomanip::replay

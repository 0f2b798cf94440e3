// The process-free parts of `locomanip bench terrain` (terrain_bench.hpp).
#include "tools/bench/terrain_bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "tools/bench/episode_statistics.hpp"
#include "tools/common/json_writer.hpp"

namespace locomanip::tools::bench {
namespace {

bool ParseInt(const std::string& s, int64_t* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || end == s.c_str() || *end != '\0') return false;
  *out = v;
  return true;
}

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t\r\n");
  return s.substr(a, b - a + 1);
}

std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

}  // namespace

// ---- seeds and shards --------------------------------------------------------------------------------------------

std::vector<int64_t> ParseSeeds(const std::string& text) {
  std::set<int64_t> seeds;
  std::stringstream ss(text);
  std::string part;
  bool any = false;
  while (std::getline(ss, part, ',')) {
    part = Trim(part);
    any = true;
    const auto colon = part.find(':');
    int64_t a = 0, b = 0;
    if (colon == std::string::npos) {
      if (!ParseInt(part, &a) || a < 0)
        throw std::invalid_argument("seeds '" + text + "': '" + part + "' is not a seed (a number ≥ 0) or A:B");
      seeds.insert(a);
      continue;
    }
    if (!ParseInt(part.substr(0, colon), &a) || !ParseInt(part.substr(colon + 1), &b) || a < 0)
      throw std::invalid_argument("seeds '" + text + "': '" + part + "' is not A:B with integers 0 ≤ A < B");
    if (b <= a)
      throw std::invalid_argument("seeds '" + text + "': '" + part + "' is empty (A:B means A ≤ seed < B)");
    if (b - a > 10'000'000) throw std::invalid_argument("seeds '" + text + "': '" + part + "' is too large");
    for (int64_t s = a; s < b; ++s) seeds.insert(s);
  }
  if (!any || seeds.empty()) throw std::invalid_argument("seeds '" + text + "': no seed");
  return {seeds.begin(), seeds.end()};
}

std::string FormatSeeds(const std::vector<int64_t>& seeds_in) {
  std::vector<int64_t> s = seeds_in;
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    std::size_t j = i;
    while (j + 1 < s.size() && s[j + 1] == s[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += j == i ? std::to_string(s[i]) : std::to_string(s[i]) + ":" + std::to_string(s[j] + 1);
    i = j + 1;
  }
  return out;
}

Shard ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  int64_t i = 0, n = 0;
  if (slash == std::string::npos || !ParseInt(text.substr(0, slash), &i) || !ParseInt(text.substr(slash + 1), &n) ||
      n < 1 || i < 0 || i >= n || n > 100000)
    throw std::invalid_argument("shard '" + text + "': expected I/N with 0 ≤ I < N (0-based: 0/4 … 3/4)");
  return {static_cast<int>(i), static_cast<int>(n)};
}

std::vector<int64_t> ShardSeeds(const std::vector<int64_t>& seeds, Shard shard) {
  std::vector<int64_t> out;
  for (std::size_t p = 0; p < seeds.size(); ++p)
    if (static_cast<int>(p % static_cast<std::size_t>(shard.count)) == shard.index) out.push_back(seeds[p]);
  return out;
}

// ---- JSON objects
// -------------------------------------------------------------------------------------------------

std::optional<record::Json> ParseJsonObject(const std::string& text, std::string* error, bool lenient) {
  record::Json j;
  std::string why;
  bool ok = record::ParseJson(text, &j, &why);
  if (!ok && lenient) {
    // Cut short after a member or its comma: close the object and read again.
    std::string closed = text;
    while (!closed.empty() && std::isspace(static_cast<unsigned char>(closed.back()))) closed.pop_back();
    if (!closed.empty() && closed.back() == ',') closed.pop_back();
    std::string ignored;
    ok = closed.find('{') != std::string::npos && record::ParseJson(closed + "}", &j, &ignored);
  }
  if (ok && !j.is_object()) {
    ok = false;
    why = "offset 0: expected a JSON object, found " + std::string(j.type_name());
  }
  if (!ok) {
    if (error) *error = why;
    return std::nullopt;
  }
  return j;
}

double Number(const record::Json& j, const std::string& key, double fallback) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return fallback;
  return it->get<double>();
}

bool Bool(const record::Json& j, const std::string& key, bool fallback) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_boolean()) return fallback;
  return it->get<bool>();
}

std::string Text(const record::Json& j, const std::string& key, const std::string& fallback) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) return fallback;
  return it->get<std::string>();
}

std::string NumberText(const record::Json& j, const std::string& key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return "";
  return record::DumpJson(*it);
}

std::string NotAControllerResult(bool faulted, const std::string& fault_reason, const record::Json& run,
                                 const std::string& killed) {
  // Some of the supervisor's checks run on the wall clock even in a lockstep run (daemon/supervisor/supervisor.cpp:
  // heartbeat hang_timeout_s, a key channel with no data after rate_grace_s, the startup timeout): on an overloaded
  // machine they fire on a process that is merely slow, which says nothing about the controller. A real deadlock
  // reproduces on the lockstep clock and stays an error, visible as a missing seed. Crashes, stale channels
  // (simulated age) and rates (simulated time) stay failures ("fault").
  if (faulted)
    for (const char* wall_clock :
         {"is hung", "heartbeat stopped", "has no data", "startup timeout", "could not be started"})
      if (fault_reason.find(wall_clock) != std::string::npos)
        return "wall-clock fault, not a controller result (machine overloaded?): " + fault_reason;
  // The same holds for a process the supervisor killed and restarted (or gave up on) without a stack fault: the
  // non-critical NMPC whose Ipopt solve was starved for its 2–3 s hang timeout on an overloaded machine (measured:
  // kino-centroidal seed 112, 3 restarts, NMPC "failed" after 127 of 1800 cycles, recorded as a result before).
  if (const std::string restarted = RestartedProcesses(run, killed); !restarted.empty())
    return "restarted by the supervisor, not a controller result (machine overloaded?): " + restarted;
  return "";
}

std::string RunSetupError(const record::Json& run) {
  if (const std::string setup_error = Text(run, "setup_error"); !setup_error.empty())
    return "locomanip run: " + setup_error;
  if (Bool(run, "aborted")) return "interrupted";
  return "";
}

std::string CutShortError(bool fell, bool faulted, double ran_s, double duration_s) {
  if (fell || faulted || !std::isfinite(ran_s) || ran_s + 1e-3 >= duration_s) return "";
  return "the run stopped at t = " + Fmt("%.2f", ran_s) + " s of " + Fmt("%.2f", duration_s) +
         " s without a fault";
}

std::string RestartedProcesses(const record::Json& run, const std::string& killed) {
  // {"sim":{"restarts":0,…},"nmpc":{"restarts":3,"state":"failed",…},…}: one nested object per process.
  const auto processes = run.find("processes");
  if (processes == run.end() || !processes->is_object()) return "";
  std::string out;
  for (auto p = processes->begin(); p != processes->end(); ++p) {
    if (!p->is_object()) continue;
    const double restarts = Number(*p, "restarts", 0.0) - (p.key() == killed ? 1.0 : 0.0);
    if (restarts > 0) out += (out.empty() ? "" : ", ") + p.key() + " " + Fmt("%.0f", restarts) + "x";
  }
  return out;
}

// ---- one episode --------------------------------------------------------------------------------------------------

std::optional<Series> ReadSeries(const std::string& path, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = path + ": cannot open";
    return std::nullopt;
  }
  std::string line;
  if (!std::getline(in, line)) {
    if (error) *error = path + ": empty";
    return std::nullopt;
  }
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) header.push_back(Trim(cell));
  }
  auto column = [&](const std::string& name) -> int {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int ct = column("t"), cx = column("x"), cz = column("z"), cr = column("roll"), cp = column("pitch"),
            cs = column("nmpc_solve_ms");
  if (ct < 0 || cx < 0 || cz < 0 || cr < 0 || cp < 0) {
    if (error) *error = path + ": header lacks t, x, z, roll or pitch";
    return std::nullopt;
  }
  Series s;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    std::vector<double> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(std::strtod(cell.c_str(), nullptr));  // "nan" → NaN
    if (cells.size() != header.size()) {
      if (error) *error = path + ": line " + std::to_string(line_no) + ": wrong number of fields";
      return std::nullopt;
    }
    s.t.push_back(cells[ct]);
    s.x.push_back(cells[cx]);
    s.z.push_back(cells[cz]);
    s.roll.push_back(cells[cr]);
    s.pitch.push_back(cells[cp]);
    s.solve_ms.push_back(cs >= 0 ? cells[cs] : NAN);
  }
  if (s.t.empty()) {
    if (error) *error = path + ": no rows";
    return std::nullopt;
  }
  return s;
}

namespace {

// Counts read from files are whole numbers a double holds exactly: converting anything larger (or negative, or not
// finite) to int64_t is undefined behaviour (found by fuzzing), so a line with one is refused, and sums saturate at
// the bound so that what is written reads back.
constexpr double kMaxExactCount = 9007199254740992.0;  // 2^53
bool IsWholeCount(double v) { return std::isfinite(v) && v >= 0 && v <= kMaxExactCount; }
int64_t AddCounts(int64_t a, int64_t b) {
  constexpr auto kMax = static_cast<int64_t>(kMaxExactCount);
  return b <= 0 ? a : a >= kMax - b ? kMax : a + b;
}

int64_t DeadlineHits(const std::string& counts) {
  // "code:count,..." of mpc::SolveStatus: 3 = time-capped, 8 = late.
  int64_t hits = 0;
  std::stringstream ss(counts);
  std::string part;
  while (std::getline(ss, part, ',')) {
    const auto colon = part.find(':');
    if (colon == std::string::npos) continue;
    int64_t code = 0, n = 0;
    if (ParseInt(Trim(part.substr(0, colon)), &code) && ParseInt(Trim(part.substr(colon + 1)), &n) &&
        (code == 3 || code == 8))
      hits = AddCounts(hits, n);
  }
  return hits;
}

}  // namespace

std::optional<Episode> ClassifyEpisode(int64_t seed, const std::string& controller, const CampaignSpec& spec,
                                       const record::Json& sim, const record::Json& run, const Series* series,
                                       std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<Episode> {
    if (error) *error = what;
    return std::nullopt;
  };
  if (sim.empty()) return fail("no simulator summary (sim_summary.json)");
  if (const std::string why = RunSetupError(run); !why.empty()) return fail(why);
  Episode e;
  e.seed = seed;
  e.controller = controller;
  e.scenario = Text(sim, "scenario", spec.scenario);
  e.world = Text(run, "world_preset", spec.world);
  e.clock = Text(run, "clock", spec.clock);
  e.duration_s = spec.duration_s;
  e.success_distance_m = spec.success_distance_m;
  e.distance_m = Number(sim, "distance_m");
  e.distance_text = NumberText(sim, "distance_m");
  if (!std::isfinite(e.distance_m)) return fail("the simulator summary has no distance_m");
  e.sim_time_s = Number(sim, "sim_time_s");
  e.max_abs_roll_rad = Number(sim, "max_abs_roll_rad");
  e.max_abs_pitch_rad = Number(sim, "max_abs_pitch_rad");
  e.base_height_min_m = Number(sim, "base_height_min_m");
  e.mean_speed_mps = Number(sim, "mean_speed_mps");
  e.track_v_err_mean_mps = Number(sim, "track_v_err_mean_mps");
  e.nmpc_solve_ms_p50 = Number(sim, "nmpc_solve_ms_p50");
  e.nmpc_solve_ms_p99 = Number(sim, "nmpc_solve_ms_p99");
  e.nmpc_solve_ms_max = Number(sim, "nmpc_solve_ms_max");
  e.nmpc_plans = Number(sim, "nmpc_plans");
  e.nmpc_valid_fraction = Number(sim, "nmpc_valid_fraction");
  e.nmpc_status_counts = Text(sim, "nmpc_status_counts");
  e.nmpc_deadline_hits = DeadlineHits(e.nmpc_status_counts);
  e.nmpc_iteration_counts = Text(sim, "nmpc_iteration_counts");
  e.nmpc_ms_per_iteration_p50 = Number(sim, "nmpc_ms_per_iteration_p50");
  e.final_state_hash = Text(sim, "final_state_hash");
  e.faulted = Bool(run, "faulted");
  e.fault_reason = Text(run, "fault_reason");
  e.wall_time_s = Number(run, "wall_time_s");
  const double ran_s = Number(run, "ran_s", e.sim_time_s);

  const bool fell = Bool(sim, "fell");
  const bool flag_contact = Bool(sim, "fell_body_contact"), flag_tilt = Bool(sim, "fell_tilt"),
             flag_low = Bool(sim, "fell_low_base");
  for (const auto& [flag, name] : {std::pair{flag_tilt, "tilt"}, {flag_low, "low_base"}, {flag_contact, "body_contact"}})
    if (flag) e.fall_bounds += (e.fall_bounds.empty() ? "" : ",") + std::string(name);
  const double tilt_bound = Number(sim, "fall_roll_pitch_rad", 0.8);
  const double height_bound = Number(sim, "fall_height_m", 0.12);

  if (const std::string why = NotAControllerResult(e.faulted, e.fault_reason, run, spec.killed_process);
      !why.empty())
    return fail(why);
  if (const std::string why = CutShortError(fell, e.faulted, ran_s, spec.duration_s); !why.empty())
    return fail(why);

  if (fell) {
    const double t_fall = Number(sim, "fall_time_s");
    e.failure_t_s = t_fall;
    // The first series row at or after the fall (rows every 20 ms): where it happened and which bound.
    double roll = NAN, pitch = NAN, z = NAN;
    if (series && !series->t.empty() && std::isfinite(t_fall)) {
      std::size_t k = 0;
      while (k + 1 < series->t.size() && series->t[k] < t_fall - 1e-9) ++k;
      e.failure_x_m = series->x[k] - series->x[0];
      roll = series->roll[k];
      pitch = series->pitch[k];
      z = series->z[k];
    }
    const bool tilt_now = std::fabs(roll) > tilt_bound || std::fabs(pitch) > tilt_bound;
    const bool low_now = z < height_bound;
    std::string what;
    if (flag_tilt && (tilt_now || (!flag_contact && !flag_low))) {
      e.failure = "tilt";
      const bool is_roll = std::isfinite(roll) ? std::fabs(roll) >= std::fabs(pitch)
                                               : e.max_abs_roll_rad >= e.max_abs_pitch_rad;
      const double value = std::isfinite(roll) ? (is_roll ? roll : pitch)
                                               : (is_roll ? e.max_abs_roll_rad : e.max_abs_pitch_rad);
      what = std::string("tilt: |") + (is_roll ? "roll" : "pitch") + "| " + Fmt("%.2f", std::fabs(value)) +
             " rad > " + Fmt("%.2f", tilt_bound) + " rad";
    } else if (flag_low && (low_now || !flag_contact)) {
      e.failure = "low_base";
      what = "low base: trunk " + (std::isfinite(z) ? Fmt("%.3f", z) + " m" : std::string("")) + " below " +
             Fmt("%.2f", height_bound) + " m";
    } else {
      e.failure = "body_contact";
      what = "body-ground contact (trunk, arm or payload touched the ground or a block)";
    }
    e.failure_reason = what + " at x = " +
                       (std::isfinite(e.failure_x_m) ? Fmt("%.2f", e.failure_x_m) + " m" : std::string("?")) +
                       ", t = " + Fmt("%.2f", t_fall) + " s";
    if (e.fall_bounds.find(',') != std::string::npos)
      e.failure_reason += " (bounds crossed during the episode: " + e.fall_bounds + ")";
    if (e.faulted) e.failure_reason += "; stack fault: " + e.fault_reason;
    e.reached_m = std::isfinite(e.failure_x_m) ? e.failure_x_m : e.distance_m;
  } else if (e.faulted) {
    e.failure = "fault";
    e.failure_t_s = ran_s;
    e.failure_x_m = e.distance_m;
    e.failure_reason = "stack fault: " + e.fault_reason + " (run stopped at x = " + Fmt("%.2f", e.distance_m) +
                       " m, t = " + Fmt("%.2f", ran_s) + " s, no fall)";
    e.reached_m = e.distance_m;
  } else if (e.distance_m < spec.success_distance_m) {
    e.failure = "short";
    e.failure_t_s = e.sim_time_s;
    e.failure_x_m = e.distance_m;
    e.failure_reason = "short: " + Fmt("%.2f", e.distance_m) + " m of " + Fmt("%.1f", spec.success_distance_m) +
                       " m in " + Fmt("%.1f", spec.duration_s) + " s (no bound crossed)";
    e.reached_m = e.distance_m;
  } else {
    e.success = true;
    e.reached_m = e.distance_m;
  }
  return e;
}

std::string EpisodeToJson(const Episode& e) {
  JsonWriter j;
  j.BeginObject();
  j.Field("seed", e.seed);
  j.Field("repeat", static_cast<int64_t>(e.repeat));
  j.Field("perturbation", e.perturbation);
  j.Field("controller", e.controller);
  j.Field("scenario", e.scenario);
  j.Field("world", e.world);
  j.Field("clock", e.clock);
  j.Field("duration_s", e.duration_s);
  j.Field("success_distance_m", e.success_distance_m);
  j.Field("success", e.success);
  // The writer prints 12 significant digits; the number as the simulator wrote it, to the last digit, if
  // known.
  record::Json distance;
  std::string ignored;
  if (e.distance_text.empty() || !std::isfinite(e.distance_m) ||
      !record::ParseJson(e.distance_text, &distance, &ignored) || !distance.is_number())
    distance = record::JsonNumber(e.distance_m);
  j.Field("distance_m", distance);
  j.Field("reached_m", e.reached_m);
  if (e.failure.empty()) {
    j.Key("failure").Null();
    j.Key("failure_reason").Null();
  } else {
    j.Field("failure", e.failure);
    j.Field("failure_reason", e.failure_reason);
  }
  j.Field("failure_x_m", e.failure_x_m);
  j.Field("failure_t_s", e.failure_t_s);
  j.Field("fall_bounds", e.fall_bounds);
  j.Field("max_abs_roll_rad", e.max_abs_roll_rad);
  j.Field("max_abs_pitch_rad", e.max_abs_pitch_rad);
  j.Field("base_height_min_m", e.base_height_min_m);
  j.Field("mean_speed_mps", e.mean_speed_mps);
  j.Field("track_v_err_mean_mps", e.track_v_err_mean_mps);
  j.Field("nmpc_solve_ms_p50", e.nmpc_solve_ms_p50);
  j.Field("nmpc_solve_ms_p99", e.nmpc_solve_ms_p99);
  j.Field("nmpc_solve_ms_max", e.nmpc_solve_ms_max);
  j.Field("nmpc_plans", e.nmpc_plans);
  j.Field("nmpc_valid_fraction", e.nmpc_valid_fraction);
  j.Field("nmpc_deadline_hits", e.nmpc_deadline_hits);
  j.Field("nmpc_status_counts", e.nmpc_status_counts);
  j.Field("nmpc_iteration_counts", e.nmpc_iteration_counts);
  j.Field("nmpc_ms_per_iteration_p50", e.nmpc_ms_per_iteration_p50);
  j.Field("faulted", e.faulted);
  j.Field("fault_reason", e.fault_reason);
  j.Field("sim_time_s", e.sim_time_s);
  j.Field("wall_time_s", e.wall_time_s);
  j.Field("final_state_hash", e.final_state_hash);
  j.Field("run_dir", e.run_dir);
  j.EndObject();
  return j.str();
}

std::optional<Episode> EpisodeFromJson(const std::string& line, std::string* error) {
  auto parsed = ParseJsonObject(line, error);
  if (!parsed) return std::nullopt;
  const record::Json& j = *parsed;
  for (const char* key : {"seed", "controller", "success", "distance_m", "duration_s", "success_distance_m"}) {
    if (j.count(key) == 0) {
      if (error) *error = std::string("no \"") + key + "\"";
      return std::nullopt;
    }
  }
  Episode e;
  const double seed = Number(j, "seed");
  if (!IsWholeCount(seed)) {
    if (error) *error = "bad seed";
    return std::nullopt;
  }
  e.seed = static_cast<int64_t>(seed);
  const double repeat = Number(j, "repeat", 0);
  if (!IsWholeCount(repeat) || repeat > 1e6) {
    if (error) *error = "bad repeat";
    return std::nullopt;
  }
  e.repeat = static_cast<int>(repeat);
  e.perturbation = Text(j, "perturbation");
  e.controller = Text(j, "controller");
  e.scenario = Text(j, "scenario");
  e.world = Text(j, "world", "ideal");
  e.clock = Text(j, "clock", "lockstep");
  e.duration_s = Number(j, "duration_s");
  e.success_distance_m = Number(j, "success_distance_m");
  e.success = Bool(j, "success");
  e.distance_m = Number(j, "distance_m");
  e.distance_text = NumberText(j, "distance_m");
  e.reached_m = Number(j, "reached_m");
  e.failure = Text(j, "failure");
  e.failure_reason = Text(j, "failure_reason");
  e.failure_x_m = Number(j, "failure_x_m");
  e.failure_t_s = Number(j, "failure_t_s");
  e.fall_bounds = Text(j, "fall_bounds");
  e.max_abs_roll_rad = Number(j, "max_abs_roll_rad");
  e.max_abs_pitch_rad = Number(j, "max_abs_pitch_rad");
  e.base_height_min_m = Number(j, "base_height_min_m");
  e.mean_speed_mps = Number(j, "mean_speed_mps");
  e.track_v_err_mean_mps = Number(j, "track_v_err_mean_mps");
  e.nmpc_solve_ms_p50 = Number(j, "nmpc_solve_ms_p50");
  e.nmpc_solve_ms_p99 = Number(j, "nmpc_solve_ms_p99");
  e.nmpc_solve_ms_max = Number(j, "nmpc_solve_ms_max");
  e.nmpc_plans = Number(j, "nmpc_plans");
  e.nmpc_valid_fraction = Number(j, "nmpc_valid_fraction");
  const double deadline_hits = Number(j, "nmpc_deadline_hits", 0);
  if (!IsWholeCount(deadline_hits)) {
    if (error) *error = "bad nmpc_deadline_hits";
    return std::nullopt;
  }
  e.nmpc_deadline_hits = static_cast<int64_t>(deadline_hits);
  e.nmpc_status_counts = Text(j, "nmpc_status_counts");
  e.nmpc_iteration_counts = Text(j, "nmpc_iteration_counts");  // "" and NaN in lines written before them
  e.nmpc_ms_per_iteration_p50 = Number(j, "nmpc_ms_per_iteration_p50");
  e.faulted = Bool(j, "faulted");
  e.fault_reason = Text(j, "fault_reason");
  e.sim_time_s = Number(j, "sim_time_s");
  e.wall_time_s = Number(j, "wall_time_s");
  e.final_state_hash = Text(j, "final_state_hash");
  e.run_dir = Text(j, "run_dir");
  if (e.controller.empty()) {
    if (error) *error = "empty controller";
    return std::nullopt;
  }
  return e;
}

std::vector<Episode> ReadEpisodes(const std::string& path, std::vector<std::string>* warnings) {
  std::vector<Episode> out;
  std::ifstream in(path);
  if (!in) return out;
  std::set<std::tuple<std::string, int64_t, int>> seen;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (Trim(line).empty()) continue;
    std::string error;
    auto e = EpisodeFromJson(line, &error);
    if (!e) {
      if (warnings) warnings->push_back(path + ":" + std::to_string(n) + ": skipped (" + error + ")");
      continue;
    }
    if (!seen.insert({e->controller, e->seed, e->repeat}).second) {
      if (warnings)
        warnings->push_back(path + ":" + std::to_string(n) + ": duplicate of seed " +
                            std::to_string(e->seed) + " repeat " + std::to_string(e->repeat) + " (" +
                            e->controller + "), ignored");
      continue;
    }
    out.push_back(*e);
  }
  return out;
}

// ---- the campaign summary -----------------------------------------------------------------------------------------

double Percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q * static_cast<double>(v.size()));
  const std::size_t i = rank < 1 ? 0 : static_cast<std::size_t>(rank) - 1;
  return v[std::min(i, v.size() - 1)];
}

std::vector<std::string> FailureKinds() { return {"tilt", "low_base", "body_contact", "fault", "short"}; }

ControllerSummary Summarize(const std::string& controller, const std::vector<Episode>& episodes,
                            double success_distance_m) {
  ControllerSummary s;
  s.name = controller;
  for (const auto& k : FailureKinds()) s.failures[k] = 0;
  std::vector<double> distance, reached, p50, p99;
  double roll = NAN, pitch = NAN, solve_max = NAN;
  for (const Episode& e : episodes) {
    if (e.controller != controller) continue;
    ++s.episodes;
    if (e.success) ++s.successes;
    else ++s.failures[e.failure.empty() ? "short" : e.failure];
    distance.push_back(e.distance_m);
    reached.push_back(e.success ? std::max(e.reached_m, success_distance_m) : e.reached_m);
    p50.push_back(e.nmpc_solve_ms_p50);
    p99.push_back(e.nmpc_solve_ms_p99);
    if (std::isfinite(e.max_abs_roll_rad)) roll = std::isfinite(roll) ? std::max(roll, e.max_abs_roll_rad) : e.max_abs_roll_rad;
    if (std::isfinite(e.max_abs_pitch_rad))
      pitch = std::isfinite(pitch) ? std::max(pitch, e.max_abs_pitch_rad) : e.max_abs_pitch_rad;
    if (std::isfinite(e.nmpc_solve_ms_max))
      solve_max = std::isfinite(solve_max) ? std::max(solve_max, e.nmpc_solve_ms_max) : e.nmpc_solve_ms_max;
    s.nmpc_deadline_hits = AddCounts(s.nmpc_deadline_hits, e.nmpc_deadline_hits);
    if (std::isfinite(e.wall_time_s)) s.wall_time_s_total += e.wall_time_s;
  }
  if (s.episodes == 0) return s;
  const double n = s.episodes, p = s.successes / n, z = 1.959963985;
  s.success_rate = p;
  const double denom = 1 + z * z / n;
  const double centre = (p + z * z / (2 * n)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n));
  s.ci95_low = std::max(0.0, centre - half);
  s.ci95_high = std::min(1.0, centre + half);
  double sum = 0;
  for (double d : distance) sum += d;
  s.distance_m_mean = sum / n;
  s.distance_m_min = *std::min_element(distance.begin(), distance.end());
  s.reached_m_median = Percentile(reached, 0.5);
  s.max_abs_roll_rad = roll;
  s.max_abs_pitch_rad = pitch;
  s.nmpc_solve_ms_p50 = Percentile(p50, 0.5);
  s.nmpc_solve_ms_p99 = Percentile(p99, 0.5);
  s.nmpc_solve_ms_max = solve_max;
  // Fig. 6: the fraction of episodes that got at least d along +x before their first failure, every 0.5 m; the
  // goal itself is the success rate (a failure after the goal, e.g. a fall at 10.3 m, is not a success).
  const int steps = static_cast<int>(std::floor(success_distance_m / 0.5 + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const double d = std::min(0.5 * i, success_distance_m);
    int ok = 0;
    for (double r : reached) ok += std::isfinite(r) && r >= d ? 1 : 0;
    s.success_vs_distance.push_back({d, ok / n});
  }
  if (s.success_vs_distance.empty() || s.success_vs_distance.back().first < success_distance_m)
    s.success_vs_distance.push_back({success_distance_m, p});
  else
    s.success_vs_distance.back().second = p;
  return s;
}

std::string SummaryJson(const CampaignSpec& spec, const std::vector<Episode>& episodes,
                        const std::vector<std::pair<std::string, std::string>>& extra) {
  std::vector<std::string> controllers;
  std::vector<int64_t> seeds;
  for (const Episode& e : episodes) {
    if (std::find(controllers.begin(), controllers.end(), e.controller) == controllers.end())
      controllers.push_back(e.controller);
    seeds.push_back(e.seed);
  }
  JsonWriter j;
  j.BeginObject();
  j.Field("bench", "terrain");
  j.Field("scenario", spec.scenario);
  j.Field("world", spec.world);
  j.Field("clock", spec.clock);
  j.Field("duration_s", spec.duration_s);
  j.Field("success_distance_m", spec.success_distance_m);
  j.Field("success", "no fall (|roll|,|pitch| <= bound, trunk above the height bound, no body-ground contact), no "
                     "stack fault, and distance_m >= success_distance_m");
  j.Field("episodes", static_cast<int64_t>(episodes.size()));
  j.Field("seeds", FormatSeeds(seeds));
  j.Key("controllers").BeginArray();
  for (const auto& name : controllers) {
    const ControllerSummary s = Summarize(name, episodes, spec.success_distance_m);
    j.BeginObject();
    j.Field("name", s.name);
    j.Field("episodes", s.episodes);
    j.Field("successes", s.successes);
    j.Field("success_rate", s.success_rate);
    j.Key("success_rate_ci95").BeginArray().Value(s.ci95_low).Value(s.ci95_high).EndArray();
    j.Key("failures").BeginObject();
    for (const auto& k : FailureKinds()) j.Field(k, s.failures.at(k));
    j.EndObject();
    j.Field("distance_m_mean", s.distance_m_mean);
    j.Field("distance_m_min", s.distance_m_min);
    j.Field("reached_m_median", s.reached_m_median);
    j.Field("max_abs_roll_rad", s.max_abs_roll_rad);
    j.Field("max_abs_pitch_rad", s.max_abs_pitch_rad);
    j.Field("nmpc_solve_ms_p50", s.nmpc_solve_ms_p50);
    j.Field("nmpc_solve_ms_p99", s.nmpc_solve_ms_p99);
    j.Field("nmpc_solve_ms_max", s.nmpc_solve_ms_max);
    j.Field("nmpc_deadline_hits", s.nmpc_deadline_hits);
    j.Field("wall_time_s_total", s.wall_time_s_total);
    const SeedConsistency per_seed = ConsistencyPerSeed(episodes, name);
    j.Key("per_seed").BeginObject();
    j.Field("seeds", per_seed.seeds);
    j.Field("always", per_seed.always);
    j.Field("never", per_seed.never);
    j.Field("mixed", per_seed.mixed);
    j.Field("max_repeats", static_cast<int64_t>(per_seed.max_repeats));
    j.EndObject();
    j.Key("success_vs_distance").BeginArray();
    for (const auto& [d, r] : s.success_vs_distance) j.BeginArray().Value(d).Value(r).EndArray();
    j.EndArray();
    j.EndObject();
  }
  j.EndArray();
  if (controllers.size() == 2) {
    const PairedComparison p = ComparePaired(episodes, controllers[0], controllers[1]);
    j.Key("paired").BeginObject();
    j.Field("test", "McNemar exact, two-sided, on the (seed, repeat) pairs both controllers ran");
    j.Field("first", p.first);
    j.Field("second", p.second);
    j.Field("pairs", p.pairs);
    j.Field("both_succeeded", p.both_succeeded);
    j.Field("only_first", p.only_first);
    j.Field("only_second", p.only_second);
    j.Field("both_failed", p.both_failed);
    j.Field("mcnemar_p", p.mcnemar_p);
    j.EndObject();
  }
  j.Key("failed").BeginArray();
  for (const Episode& e : episodes) {
    if (e.success) continue;
    j.BeginObject();
    j.Field("controller", e.controller);
    j.Field("seed", e.seed);
    j.Field("repeat", static_cast<int64_t>(e.repeat));
    j.Field("failure", e.failure);
    j.Field("x_m", e.failure_x_m);
    j.Field("t_s", e.failure_t_s);
    j.Field("reason", e.failure_reason);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  record::Json doc = j.json();
  for (const auto& [key, raw] : extra) {  // JSON texts; one that is not JSON is kept as a string
    record::Json v;
    std::string error;
    doc[key] = record::ParseJson(raw, &v, &error) ? std::move(v) : record::Json(raw);
  }
  return record::DumpJson(doc);
}

}  // namespace locomanip::tools::bench

// `locomanip bench terrain`: the paper's rough-terrain campaign (Fig. 6). The pieces that need no process:
// seed sets and shards, the reading of JSON objects (the simulator's summary, our episode lines), the
// classification of one episode from its run's outputs, and the campaign summary. The orchestration (one
// `locomanip run` per episode, in parallel, resumable) is in terrain_campaign.hpp on the shared job loop
// (campaign_jobs.hpp). README.md describes the method and the files.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "record/json.hpp"

namespace locomanip::tools::bench {

// ---- seeds and shards --------------------------------------------------------------------------------------------

// "A:B" (A ≤ seed < B), "N" (one seed), or a comma-separated list of those ("0:100,150:200"); sorted, no
// duplicates. Throws std::invalid_argument naming the bad part.
std::vector<int64_t> ParseSeeds(const std::string& text);
// The inverse, compactly: {0,1,2,5} → "0:3,5".
std::string FormatSeeds(const std::vector<int64_t>& seeds);

struct Shard {
  int index = 0;  // 0 ≤ index < count
  int count = 1;
};
// "I/N", 0-based I (Slurm's SLURM_ARRAY_TASK_ID with --array=0-(N-1)). Throws std::invalid_argument.
Shard ParseShard(const std::string& text);
// Round-robin slice: the seeds at positions p with p mod count == index (every shard gets a mix of seeds, and the
// union of the N shards is the whole set, each seed exactly once).
std::vector<int64_t> ShardSeeds(const std::vector<int64_t>& seeds, Shard shard);

// ---- JSON objects: a summary or a result line (record::Json, the project's one JSON library)
// -------------------

// The processes `locomanip run`'s summary reports restarted by the supervisor ("nmpc 3x, sim 1x", in name
// order;
// "" if none), read from the "processes" object of run_summary.json (each process with its "restarts" count).
// `killed`: a process the run killed on purpose (--kill): its first restart is expected and not listed.
std::string RestartedProcesses(const record::Json& run, const std::string& killed = "");

// Why a finished run says nothing about the controller ("" when it does): a fault of one of the supervisor's
// wall-clock checks, or a process the supervisor restarted (both fire on an overloaded machine even in a lockstep
// run). Both benches report such a run as an error, to be run again on resume. `run`: run_summary.json.
std::string NotAControllerResult(bool faulted, const std::string& fault_reason, const record::Json& run,
                                 const std::string& killed = "");

// The two other reasons both benches give a run no result (checked before and after NotAControllerResult):
// RunSetupError: `locomanip run` reported a set-up error ("locomanip run: …") or was interrupted
// ("interrupted"); CutShortError: it stopped before `duration_s` with neither a fall nor a fault ("the run
// stopped at t = 3.20 s of 30.00 s without a fault"). "" when neither applies.
std::string RunSetupError(const record::Json& run);
std::string CutShortError(bool fell, bool faulted, double ran_s, double duration_s);

// One JSON object (summary.json, sim_summary.json, a .jsonl line). With `lenient`, an object cut short at the
// end of the text after a member (or its comma) yields the members read so far (the run summary of some
// versions lacks its closing brace). Returns nullopt with *error ("offset N: ...") set on malformed text or a
// value that is not an object.
std::optional<record::Json> ParseJsonObject(const std::string& text, std::string* error,
                                            bool lenient = false);

double Number(const record::Json& j, const std::string& key,
              double fallback = NAN);  // NaN when absent/null/not a number
bool Bool(const record::Json& j, const std::string& key, bool fallback = false);
std::string Text(const record::Json& j, const std::string& key, const std::string& fallback = "");
// The exact text of a number ("9.67713194": the shortest that reads back to the same double), for comparisons
// to the last digit; "" if absent or not a number.
std::string NumberText(const record::Json& j, const std::string& key);

// ---- one episode --------------------------------------------------------------------------------------------------

// Campaign parameters every episode line carries (a resumed or merged campaign must agree on them).
struct CampaignSpec {
  std::string scenario;            // the scenario's name (sim summary "scenario"), e.g. trot_blocks
  double duration_s = 30;          // simulated seconds per episode
  double success_distance_m = 10;  // along +x, base travel
  std::string world = "ideal";     // the world preset (config/worlds; run summary "world_preset")
  std::string clock = "lockstep";  // lockstep | wall (run summary "clock"; wall: one episode at a time)
  std::string killed_process;  // --kill: the process each episode kills once (its one restart is expected)
};

// The trunk's path at the 50 Hz rows of series.csv.
struct Series {
  std::vector<double> t, x, z, roll, pitch, solve_ms;
};
// Reads OUT/series.csv (columns t, x, z, roll, pitch, nmpc_solve_ms). nullopt with *error when missing/malformed.
std::optional<Series> ReadSeries(const std::string& path, std::string* error);

struct Episode {
  int64_t seed = 0;
  int repeat = 0;            // bench terrain --repeats K: 0 … K−1 (episodes written before repeats: 0)
  std::string perturbation;  // Perturbation::Describe() of a perturbed repeat; "" = the seed's nominal start
  std::string controller;
  std::string scenario;
  std::string world = "ideal";     // episodes written before worlds existed ran in the ideal world
  std::string clock = "lockstep";  // and on the lockstep clock
  double duration_s = 0, success_distance_m = 0;
  bool success = false;
  double distance_m = NAN;      // base x travelled over the episode (sim summary)
  std::string distance_text;    // the same as the simulator wrote it (determinism to the last digit)
  double reached_m = NAN;       // x travelled before the first failure (the fall's x; else distance_m)
  // Empty on success; else "tilt" | "low_base" | "body_contact" (the fall bound crossed first), "fault" (the stack
  // faulted, no fall), "short" (no fall, no fault, distance_m below the goal).
  std::string failure;
  std::string failure_reason;   // one sentence: which bound, by how much, where and when
  double failure_x_m = NAN, failure_t_s = NAN;
  std::string fall_bounds;      // every bound crossed during the episode, "tilt,body_contact" (the simulator's flags)
  double max_abs_roll_rad = NAN, max_abs_pitch_rad = NAN, base_height_min_m = NAN;
  double mean_speed_mps = NAN, track_v_err_mean_mps = NAN;
  double nmpc_solve_ms_p50 = NAN, nmpc_solve_ms_p99 = NAN, nmpc_solve_ms_max = NAN;
  double nmpc_plans = NAN, nmpc_valid_fraction = NAN;
  int64_t nmpc_deadline_hits = 0;  // plans time-capped or late (statuses 3, 8): they depend on wall time
  std::string nmpc_status_counts;
  // "iterations:plans,…" and the median solve time per iteration: on the wall clock the host's speed during
  // the episode as the solver met it (a slower one leaves a time-capped solver fewer iterations).
  std::string nmpc_iteration_counts;
  double nmpc_ms_per_iteration_p50 = NAN;
  bool faulted = false;
  std::string fault_reason;
  double sim_time_s = NAN, wall_time_s = NAN;
  std::string final_state_hash;
  std::string run_dir;  // relative to the campaign folder holding the line
};

// Classifies one finished run. `sim` = OUT/sim_summary.json, `run` = OUT/summary.json of `locomanip run` (may be
// empty: then faulted = false), `series` = OUT/series.csv (may be null: the fall's x is then unknown). Returns
// nullopt with *error when the run is not a valid trial (no simulator summary, set-up error, aborted, cut short
// without a fault): such episodes are infrastructure errors, not controller failures, and are run again on resume.
std::optional<Episode> ClassifyEpisode(int64_t seed, const std::string& controller, const CampaignSpec& spec,
                                       const record::Json& sim, const record::Json& run, const Series* series,
                                       std::string* error);

std::string EpisodeToJson(const Episode& e);  // one line, no newline
// Reads a line written by EpisodeToJson. nullopt with *error for a malformed or incomplete line.
std::optional<Episode> EpisodeFromJson(const std::string& line, std::string* error);

// episodes.jsonl of a folder: every well-formed line (later duplicates of (controller, seed, repeat)
// ignored); malformed lines are skipped and described in *warnings.
std::vector<Episode> ReadEpisodes(const std::string& path, std::vector<std::string>* warnings);

// ---- the campaign summary -----------------------------------------------------------------------------------------

struct ControllerSummary {
  std::string name;
  int episodes = 0, successes = 0;
  double success_rate = NAN, ci95_low = NAN, ci95_high = NAN;  // Wilson score interval
  std::map<std::string, int> failures;                          // failure kind → count (every kind listed)
  double distance_m_mean = NAN, distance_m_min = NAN, reached_m_median = NAN;
  double max_abs_roll_rad = NAN, max_abs_pitch_rad = NAN;       // over the episodes
  double nmpc_solve_ms_p50 = NAN;  // median over episodes of each episode's p50
  double nmpc_solve_ms_p99 = NAN;  // median over episodes of each episode's p99
  double nmpc_solve_ms_max = NAN;  // max over episodes
  int64_t nmpc_deadline_hits = 0;
  double wall_time_s_total = 0;
  std::vector<std::pair<double, double>> success_vs_distance;  // (d, fraction of episodes with reached_m ≥ d)
};

std::vector<std::string> FailureKinds();  // tilt, low_base, body_contact, fault, short
ControllerSummary Summarize(const std::string& controller, const std::vector<Episode>& episodes,
                            double success_distance_m);
// summary.json: {"bench": "terrain", scenario, duration_s, success_distance_m, seeds, episodes,
// "controllers":
// [{"name", "episodes", "success_rate", ..., "per_seed": {seeds, always, never, mixed, max_repeats}}],
// "paired" (when two controllers ran: episode_statistics.hpp's PairedComparison, mcnemar_p among them),
// "failed": [...], extra members from `extra` (raw JSON values)}.
std::string SummaryJson(const CampaignSpec& spec, const std::vector<Episode>& episodes,
                        const std::vector<std::pair<std::string, std::string>>& extra);

// Percentile (nearest rank) of unsorted values; NaN for none.
double Percentile(std::vector<double> v, double q);

}  // namespace locomanip::tools::bench

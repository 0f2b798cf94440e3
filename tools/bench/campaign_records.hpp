// The result-record pieces both campaign programs write the same way: the line of errors.jsonl (a run that
// is no result, run again on resume), the raw JSON values their summary.json gets beside its results, and
// the sibling plot program drawn over the campaign folder. The result lines themselves (episodes.jsonl,
// trials.jsonl) are each program's own: terrain_bench.hpp, robustness_results.hpp.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tools/common/json_writer.hpp"

namespace locomanip::tools::bench {

// One line of errors.jsonl (no newline): the run's identity as `identity` writes it (terrain: seed, repeat,
// controller; robustness: suite, controller, trial, value), then error, exit_code, run_dir, wall_time_s.
std::string ErrorRecordJson(const std::function<void(JsonWriter&)>& identity, const std::string& error,
                            int exit_code, const std::string& run_dir, double wall_time_s);

std::string JsonQuoted(const std::string& s);                    // "text", escaped
std::string JsonStringArray(const std::vector<std::string>& v);  // ["a","b"]

// Runs the plot program `program_name` beside this executable (locomanip-plot-terrain) on `out_dir`, its
// output in out_dir/plot.log, and waits for it. Returns its exit status, or -1 when it is missing; a missing
// program and exit 3 (python3 without matplotlib) are warned about on stderr, prefixed by `prog`.
int RunSiblingPlot(const std::string& prog, const std::string& program_name, const std::string& out_dir);

}  // namespace locomanip::tools::bench

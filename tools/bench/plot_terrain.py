#!@LOCOMANIP_PLOT_PYTHON@
"""locomanip plot-terrain: the plots of a `locomanip bench terrain` campaign.

usage: locomanip plot-terrain CAMPAIGN_DIR [--out DIR]
       locomanip plot-terrain --check          (exit 0 if matplotlib is usable, 3 if not)

Reads CAMPAIGN_DIR/episodes.jsonl (one JSON object per episode, written by locomanip-bench-terrain or its merge)
and writes into DIR (default: CAMPAIGN_DIR)
  success_vs_distance.png  the paper's Fig. 6: per controller, the fraction of episodes that travelled at least d
                           metres along +x before their first failure (fall or stack fault), d from 0 to the goal;
                           the value at the goal is the success rate; ticks below the axis mark where episodes failed
                           (colour = the bound crossed first);
  solve_time_hist.png      NMPC solve times per controller, pooled over the episodes: the latest plan's solve time at
                           every 20 ms row of each episode's series.csv (about 5 of every 6 plans at 60 Hz); if no
                           series is found, the per-episode p50 and p99 instead.

Exit status: 0 plots written, 2 missing or malformed input, 3 matplotlib unavailable (python3-matplotlib).
Installed as build/bin/locomanip-plot-terrain (tools/bench/CMakeLists.txt).
"""
import argparse
import csv
import json
import math
import os
import sys

PROG = "locomanip plot-terrain"
FAILURE_COLOURS = {"tilt": "tab:red", "low_base": "tab:purple", "body_contact": "tab:orange", "fault": "tab:gray",
                   "short": "tab:olive"}


class InputError(Exception):
    pass


def import_pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        return plt
    except Exception:
        return None


def read_episodes(campaign):
    path = os.path.join(campaign, "episodes.jsonl")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file (locomanip bench terrain writes it)")
    episodes = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                e = json.loads(line)
            except json.JSONDecodeError as err:
                print(f"{PROG}: warning: {path}:{n}: skipped ({err})", file=sys.stderr)
                continue
            for key in ("seed", "controller", "success", "distance_m"):
                if key not in e:
                    raise InputError(f"{path}:{n}: no \"{key}\"")
            episodes.append(e)
    if not episodes:
        raise InputError(f"{path}: no episodes")
    return episodes


def reached(e, goal):
    r = e.get("reached_m")
    if r is None or not isinstance(r, (int, float)) or math.isnan(r):
        r = e["distance_m"] if e["distance_m"] is not None else 0.0
    return max(r, goal) if e["success"] else r


def solve_times(campaign, e):
    rd = e.get("run_dir") or ""
    path = os.path.join(campaign, rd, "series.csv")
    if not rd or not os.path.isfile(path):
        return None
    values = []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = [h.strip() for h in next(reader, [])]
        if "nmpc_solve_ms" not in header:
            return None
        col = header.index("nmpc_solve_ms")
        last = None
        for row in reader:
            if len(row) <= col:
                continue
            try:
                v = float(row[col])
            except ValueError:
                continue
            if math.isnan(v) or v == last:  # a row repeats the latest plan only if no new plan came in 20 ms
                continue
            values.append(v)
            last = v
    return values


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("campaign", nargs="?")
    ap.add_argument("--out")
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args(argv)
    plt = import_pyplot()
    if args.check:
        return 0 if plt else 3
    if not args.campaign:
        ap.error("CAMPAIGN_DIR is required")
    try:
        episodes = read_episodes(args.campaign)
    except InputError as err:
        print(f"{PROG}: {err}", file=sys.stderr)
        return 2
    if plt is None:
        print(f"{PROG}: matplotlib is not available (install python3-matplotlib)", file=sys.stderr)
        return 3
    out = args.out or args.campaign
    os.makedirs(out, exist_ok=True)
    goal = float(episodes[0].get("success_distance_m", 10.0))
    scenario = episodes[0].get("scenario", "?")
    duration = episodes[0].get("duration_s", float("nan"))
    controllers = []
    for e in episodes:
        if e["controller"] not in controllers:
            controllers.append(e["controller"])

    # Fig. 6: success rate as a function of the travelled distance.
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for i, c in enumerate(controllers):
        eps = [e for e in episodes if e["controller"] == c]
        n = len(eps)
        r = sorted(reached(e, goal) for e in eps)
        ds = [goal * k / 400.0 for k in range(401)]
        rate = [sum(1 for x in r if x >= d) / n for d in ds]
        succ = sum(1 for e in eps if e["success"]) / n
        rate[-1] = succ
        line, = ax.step(ds, [100 * v for v in rate], where="post", linewidth=2,
                        label=f"{c}: {100 * succ:.1f} % of {n} reach {goal:g} m")
        ax.plot([goal], [100 * succ], "o", color=line.get_color())
        for e in eps:
            if e["success"]:
                continue
            x = reached(e, goal)
            ax.plot([x], [-4 - 4 * i], "|", markersize=10, mew=2,
                    color=FAILURE_COLOURS.get(e.get("failure") or "short", "black"))
    for kind, colour in FAILURE_COLOURS.items():
        if any((e.get("failure") or "") == kind for e in episodes if not e["success"]):
            ax.plot([], [], "|", color=colour, mew=2, markersize=10, label=f"failed: {kind}")
    ax.set_xlim(0, goal * 1.02)
    ax.set_ylim(-4 - 4 * len(controllers), 105)
    ax.set_xlabel("distance travelled along +x before the first failure (m)")
    ax.set_ylabel("episodes still going (%)")
    ax.set_title(f"{scenario}: success rate vs distance ({len(episodes)} episodes, {duration:g} s each)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "success_vs_distance.png"), dpi=120)
    plt.close(fig)

    # Solve-time histogram.
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    source = "series.csv rows (latest plan every 20 ms)"
    for c in controllers:
        eps = [e for e in episodes if e["controller"] == c]
        pooled, found = [], 0
        for e in eps:
            v = solve_times(args.campaign, e)
            if v:
                pooled += v
                found += 1
        if pooled:
            ps = sorted(pooled)
            p50 = ps[len(ps) // 2]
            p99 = ps[min(len(ps) - 1, int(math.ceil(0.99 * len(ps))) - 1)]
            hi = max(ps)
            lo = max(min(v for v in ps if v > 0) if any(v > 0 for v in ps) else 0.1, 1e-3)
            hi = max(hi, lo * 1.01)
            bins = [lo * (hi / lo) ** (k / 60.0) for k in range(61)]  # log-spaced: the tail of a long-tailed time
            ax.set_xscale("log")
            ax.hist(pooled, bins=bins, alpha=0.6, log=True,
                    label=f"{c}: {len(pooled)} solves from {found} episodes, p50 {p50:.1f} ms, p99 {p99:.1f} ms, "
                          f"max {max(ps):.1f} ms")
        else:
            source = "per-episode p50 / p99 (no series.csv found)"
            for key in ("nmpc_solve_ms_p50", "nmpc_solve_ms_p99"):
                vals = [e[key] for e in eps if isinstance(e.get(key), (int, float))]
                if vals:
                    ax.hist(vals, bins=20, alpha=0.6, label=f"{c}: episode {key[-3:]}")
    ax.set_xlabel("NMPC solve time (ms, wall; log scale)" if ax.get_xscale() == "log" else "NMPC solve time (ms, wall)")
    ax.set_ylabel("count")
    ax.set_title(f"NMPC solve times: {source}")
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "solve_time_hist.png"), dpi=120)
    plt.close(fig)
    print(os.path.join(out, "success_vs_distance.png"))
    print(os.path.join(out, "solve_time_hist.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

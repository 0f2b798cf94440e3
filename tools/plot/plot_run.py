#!@LOCOMANIP_PLOT_PYTHON@
"""locomanip plot: the plots of a run from the simulator's evaluation series.

usage: locomanip plot RUN_DIR|SERIES_CSV [--out DIR] [--scenario NAME]
       locomanip plot --check          (exit 0 if matplotlib is usable, 3 if not)

Reads series.csv (written by locomanip-sim into its --out-dir at exit: tools/sim/evaluation.hpp) and writes into
DIR (default: the CSV's folder)
  velocity.png    commanded vs achieved trunk velocity in the heading frame (vx, vy) and yaw rate over time; the
                  title names the scenario and the mean tracking error;
  trajectory.png  the x-y path, the base height and roll/pitch over time;
  arm_tracking.png  (series with the arm columns) reference arm joint targets vs the simulator's arm joints, one
                  panel per joint, with the RMS tracking error per joint (the paper's Fig. 5); the velocity plot
                  is the paper's Fig. 4 (commanded vs achieved base velocity).
The scenario name and the tracking errors come from sim_summary.json beside the CSV when it is there (the
simulator's 1 kHz numbers), else from the series itself.

Exit status: 0 plots written, 2 missing or malformed input, 3 matplotlib unavailable (python3-matplotlib,
tools/install-deps.sh). Installed as build/bin/locomanip-plot (tools/plot/CMakeLists.txt).
"""
import argparse
import csv
import json
import math
import os
import sys

PROG = "locomanip plot"
REQUIRED = ["t", "cmd_vx", "cmd_vy", "cmd_yaw_rate", "vx", "vy", "yaw_rate", "x", "y", "z", "roll", "pitch"]


class InputError(Exception):
    pass


def import_pyplot():
    """matplotlib with the Agg backend (no display), or None."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        return plt
    except Exception:  # ImportError, or a broken installation
        return None


def read_series(path):
    """series.csv → dict column → list of floats. Raises InputError naming the file, line and problem."""
    if not os.path.exists(path):
        raise InputError(f"{path}: no such file (locomanip-sim writes series.csv into its --out-dir at exit)")
    if not os.path.isfile(path):
        raise InputError(f"{path}: not a file")
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError(f"{path}: empty file (expected a header line: {','.join(REQUIRED)},...)")
        except (csv.Error, UnicodeDecodeError) as e:
            raise InputError(f"{path}: line 1: not CSV text ({e})")
        header = [h.strip() for h in header]
        missing = [c for c in REQUIRED if c not in header]
        if missing:
            raise InputError(f"{path}: line 1: header lacks column(s) {', '.join(missing)} "
                             f"(found: {','.join(header)})")
        columns = {name: [] for name in header}
        try:
            for row in reader:
                line = reader.line_num
                if not row or all(not cell.strip() for cell in row):
                    continue
                if len(row) != len(header):
                    raise InputError(f"{path}: line {line}: {len(row)} fields, the header has {len(header)}")
                for name, cell in zip(header, row):
                    try:
                        columns[name].append(float(cell))
                    except ValueError:
                        raise InputError(f"{path}: line {line}: column '{name}': '{cell}' is not a number")
        except (csv.Error, UnicodeDecodeError) as e:
            raise InputError(f"{path}: line {reader.line_num}: not CSV text ({e})")
    if not columns["t"]:
        raise InputError(f"{path}: no data rows after the header")
    t = columns["t"]
    if any(not math.isfinite(v) for v in t) or any(b < a for a, b in zip(t, t[1:])):
        raise InputError(f"{path}: column 't' must be finite and non-decreasing")
    return columns


def read_summary(path):
    """sim_summary.json beside the series, or {} (a broken one is a warning, not an error)."""
    if not os.path.exists(path):
        return {}
    try:
        with open(path) as f:
            value = json.load(f)
        return value if isinstance(value, dict) else {}
    except (OSError, ValueError) as e:
        print(f"{PROG}: warning: ignoring {path}: {e}", file=sys.stderr)
        return {}


def tracking_errors(s):
    """Mean |e| over the rows with a nonzero command, from the series: (planar |v| m/s, yaw rate rad/s) or None."""
    ev, ew = [], []
    for i in range(len(s["t"])):
        cx, cy, cw = s["cmd_vx"][i], s["cmd_vy"][i], s["cmd_yaw_rate"][i]
        if cx == 0 and cy == 0 and cw == 0:
            continue
        ev.append(math.hypot(cx - s["vx"][i], cy - s["vy"][i]))
        ew.append(abs(cw - s["yaw_rate"][i]))
    if not ev:
        return None
    return sum(ev) / len(ev), sum(ew) / len(ew)


def command_spans(s):
    """[t0, t1) intervals where the reference was absent or stale (cmd_fresh == 0), for shading."""
    if "cmd_fresh" not in s:
        return []
    t, fresh = s["t"], s["cmd_fresh"]
    spans, start = [], None
    for i in range(len(t)):
        if fresh[i] == 0 and start is None:
            start = t[i]
        if fresh[i] != 0 and start is not None:
            spans.append((start, t[i]))
            start = None
    if start is not None:
        spans.append((start, t[-1]))
    return spans


def plot_velocity(plt, s, title, path):
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 8))
    rows = [("cmd_vx", "vx", "$v_x$ (heading frame) [m/s]"), ("cmd_vy", "vy", "$v_y$ (heading frame) [m/s]"),
            ("cmd_yaw_rate", "yaw_rate", "yaw rate [rad/s]")]
    spans = command_spans(s)
    for ax, (cmd, achieved, label) in zip(axes, rows):
        for i, (a, b) in enumerate(spans):
            ax.axvspan(a, b, color="0.9", zorder=0, label="no fresh reference (zero command)" if i == 0 else None)
        ax.plot(s["t"], s[cmd], "--", color="tab:orange", linewidth=1.8, label="commanded")
        ax.plot(s["t"], s[achieved], "-", color="tab:blue", linewidth=1.2, label="achieved (ground truth)")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("simulated time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    # The title also as PNG text metadata (tEXt "Title"), so tools and tests can read it without OCR.
    fig.savefig(path, dpi=100, metadata={"Title": title.replace("\n", ": ")})
    plt.close(fig)


ARM_JOINTS = 4


def has_arm_columns(s):
    return all(f"arm_q_ref_{j}" in s and f"arm_q_{j}" in s for j in range(ARM_JOINTS))


def arm_rms_errors(s):
    """Per joint: RMS of (reference - actual) over the rows with a reference target, or None (no target at all)."""
    out = []
    for j in range(ARM_JOINTS):
        e = [r - a for r, a in zip(s[f"arm_q_ref_{j}"], s[f"arm_q_{j}"]) if math.isfinite(r) and math.isfinite(a)]
        out.append(math.sqrt(sum(v * v for v in e) / len(e)) if e else None)
    return out


def plot_arm_tracking(plt, s, scenario, path):
    fig, axes = plt.subplots(ARM_JOINTS, 1, sharex=True, figsize=(10, 9))
    rms = arm_rms_errors(s)
    for j, ax in enumerate(axes):
        ax.plot(s["t"], [math.degrees(v) for v in s[f"arm_q_ref_{j}"]], "--", color="tab:orange", linewidth=1.8,
                label="reference (teleop arm_q)")
        ax.plot(s["t"], [math.degrees(v) for v in s[f"arm_q_{j}"]], "-", color="tab:blue", linewidth=1.2,
                label="actual (simulator)")
        err = "no reference" if rms[j] is None else f"RMS error {math.degrees(rms[j]):.2f} deg"
        ax.set_ylabel(f"joint {j + 1} [deg]")
        ax.set_title(f"arm joint {j + 1}: {err}", fontsize="small", loc="left")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("simulated time [s]")
    errors = ", ".join(f"{j + 1}: " + ("none" if e is None else f"{math.degrees(e):.2f}") for j, e in enumerate(rms))
    title = f"{scenario}: arm joint tracking (Fig. 5 style)\nRMS error per joint [deg] {errors}"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Title": title.replace("\n", ": ")})
    plt.close(fig)


def plot_trajectory(plt, s, scenario, path):
    fig = plt.figure(figsize=(12, 6))
    grid = fig.add_gridspec(2, 2)
    ax_xy = fig.add_subplot(grid[:, 0])
    ax_xy.plot(s["x"], s["y"], "-", color="tab:blue", label="base path")
    ax_xy.plot(s["x"][0], s["y"][0], "o", color="tab:green", label="start")
    ax_xy.plot(s["x"][-1], s["y"][-1], "s", color="tab:red", label="end")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.grid(True, alpha=0.3)
    ax_xy.legend(loc="best", fontsize="small")
    ax_xy.set_title("x-y path (world)")
    ax_z = fig.add_subplot(grid[0, 1])
    ax_z.plot(s["t"], s["z"], color="tab:blue")
    ax_z.set_ylabel("base height z [m]")
    ax_z.grid(True, alpha=0.3)
    ax_rp = fig.add_subplot(grid[1, 1], sharex=ax_z)
    ax_rp.plot(s["t"], [math.degrees(v) for v in s["roll"]], label="roll")
    ax_rp.plot(s["t"], [math.degrees(v) for v in s["pitch"]], label="pitch")
    ax_rp.set_ylabel("angle [deg]")
    ax_rp.set_xlabel("simulated time [s]")
    ax_rp.grid(True, alpha=0.3)
    ax_rp.legend(loc="best", fontsize="small")
    title = f"{scenario}: base trajectory"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Title": title})
    plt.close(fig)


def main(argv):
    parser = argparse.ArgumentParser(prog=PROG, description="plots of a run from its series.csv")
    parser.add_argument("input", nargs="?", help="run directory (with series.csv) or a series CSV file")
    parser.add_argument("--out", help="directory for the PNGs (default: the CSV's directory)")
    parser.add_argument("--scenario", help="scenario name for the titles (default: from sim_summary.json)")
    parser.add_argument("--check", action="store_true", help="only check that matplotlib is usable")
    args = parser.parse_args(argv)

    plt = import_pyplot()
    if plt is None:
        print(f"{PROG}: matplotlib is not available to {sys.executable} "
              "(install python3-matplotlib: tools/install-deps.sh)", file=sys.stderr)
        return 3
    if args.check:
        return 0
    if not args.input:
        parser.print_usage(sys.stderr)
        print(f"{PROG}: error: give a run directory or a series CSV", file=sys.stderr)
        return 2

    csv_path = os.path.join(args.input, "series.csv") if os.path.isdir(args.input) else args.input
    run_dir = os.path.dirname(os.path.abspath(csv_path))
    out_dir = args.out or run_dir
    try:
        series = read_series(csv_path)
    except InputError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    summary = read_summary(os.path.join(run_dir, "sim_summary.json"))
    scenario = args.scenario or summary.get("scenario") or "unnamed scenario"

    v_err, w_err = summary.get("track_v_err_mean_mps"), summary.get("track_yaw_rate_err_mean_radps")
    if not isinstance(v_err, (int, float)) or not isinstance(w_err, (int, float)):
        from_series = tracking_errors(series)
        v_err, w_err = from_series if from_series else (None, None)
    if v_err is None:
        error_text = "no velocity command (mean tracking error undefined)"
    else:
        error_text = f"mean tracking error |v| {v_err:.3f} m/s, yaw rate {w_err:.3f} rad/s"
    title = f"{scenario}: commanded vs achieved base velocity (Fig. 4 style)\n{error_text}"

    try:
        os.makedirs(out_dir, exist_ok=True)
        velocity_png = os.path.join(out_dir, "velocity.png")
        trajectory_png = os.path.join(out_dir, "trajectory.png")
        plot_velocity(plt, series, title, velocity_png)
        plot_trajectory(plt, series, scenario, trajectory_png)
        arm_png = None
        if has_arm_columns(series):
            arm_png = os.path.join(out_dir, "arm_tracking.png")
            plot_arm_tracking(plt, series, scenario, arm_png)
    except OSError as e:
        print(f"{PROG}: error: cannot write the plots: {e}", file=sys.stderr)
        return 2
    print(f"velocity plot: {velocity_png}")
    print(f"trajectory plot: {trajectory_png}")
    if arm_png:
        print(f"arm tracking plot: {arm_png}")
    else:
        print(f"{PROG}: no arm tracking plot: the series has no arm_q_ref_*/arm_q_* columns (an older simulator)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

#!@LOCOMANIP_PLOT_PYTHON@
"""locomanip plot-robustness: pass/fail against the bisected parameter of a `locomanip bench robustness` folder.

usage: locomanip plot-robustness OUT_DIR

Reads OUT_DIR/summary.json (the suites and their brackets) and OUT_DIR/trials.jsonl (one line per trial) and writes,
for every bisection suite, OUT_DIR/bisect_<suite>.png: one row per controller, each trial at its reported value
(parameter x scale, e.g. impulse in N s) as a green circle (pass) or a red cross (fail) numbered in the order the
search ran them, the final bracket [largest pass, smallest fail] shaded. Prints one "plot: PATH" line per PNG.

Exit status: 0 written (or nothing to plot), 2 missing or malformed input, 3 matplotlib unavailable.
Installed as build/bin/locomanip-plot-robustness (tools/bench/CMakeLists.txt).
"""
import json
import math
import os
import sys

PROG = "locomanip plot-robustness"


def import_pyplot():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        return plt
    except Exception:
        return None


def number(v):
    try:
        f = float(v)
        return f if math.isfinite(f) else None
    except (TypeError, ValueError):
        return None


def main(argv):
    if len(argv) != 1:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    plt = import_pyplot()
    if plt is None:
        print(f"{PROG}: matplotlib is not available to {sys.executable} (python3-matplotlib)", file=sys.stderr)
        return 3
    out = argv[0]
    try:
        with open(os.path.join(out, "summary.json")) as f:
            summary = json.load(f)
        trials = []
        with open(os.path.join(out, "trials.jsonl")) as f:
            for n, line in enumerate(f, 1):
                if line.strip():
                    try:
                        trials.append(json.loads(line))
                    except ValueError as e:
                        print(f"{PROG}: warning: trials.jsonl:{n}: skipped: {e}", file=sys.stderr)
    except (OSError, ValueError) as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2

    for suite in summary.get("suites", []):
        if suite.get("kind") != "bisect":
            continue
        b = suite["bisect"]
        name, report = suite["name"], b["report_name"]
        cells = suite.get("controllers", [])
        if not cells:
            continue
        fig, ax = plt.subplots(figsize=(10, 1.6 + 1.1 * len(cells)))
        for row, cell in enumerate(cells):
            mine = [t for t in trials if t.get("suite") == name and t.get("controller") == cell["name"]
                    and t.get("fingerprint") == suite.get("fingerprint") and t.get("bisect")]
            mine.sort(key=lambda t: t.get("trial", ""))
            lo = number(cell.get(f"largest_pass_{report}"))
            hi = number(cell.get(f"smallest_fail_{report}"))
            if lo is not None and hi is not None:
                ax.fill_between([lo, hi], row - 0.3, row + 0.3, color="0.85", zorder=0)
            for k, t in enumerate(mine):
                x = number(t.get("reported_value"))
                if x is None:
                    continue
                ok = bool(t.get("pass"))
                ax.plot(x, row, "o" if ok else "x", color="tab:green" if ok else "tab:red", markersize=9,
                        markeredgewidth=2, label=("pass" if ok else "fail") if row == 0 else None)
                ax.annotate(str(k), (x, row), textcoords="offset points", xytext=(0, 9), ha="center",
                            fontsize="small")
            text = "largest pass " + ("none" if lo is None else f"{lo:.4g}")
            if hi is not None:
                text += f", first fail {hi:.4g}"
            ax.annotate(text, (1.0, row), xycoords=("axes fraction", "data"), xytext=(6, 0),
                        textcoords="offset points", va="center", fontsize="small")
        ax.set_yticks(range(len(cells)))
        ax.set_yticklabels([c["name"] for c in cells])
        ax.set_ylim(-0.7, len(cells) - 0.3)
        scale = b.get("report_scale", 1)
        ax.set_xlabel(f"{report} ({b['parameter']} x {scale:g})")
        ax.grid(True, axis="x", alpha=0.3)
        handles, labels = ax.get_legend_handles_labels()
        seen = {}
        for h, l in zip(handles, labels):
            seen.setdefault(l, h)
        if seen:
            ax.legend(seen.values(), seen.keys(), loc="upper left", fontsize="small")
        title = f"{name}: pass / fail against {report} (numbers: order of the bisection trials)"
        ax.set_title(title, fontsize="medium")
        fig.tight_layout()
        path = os.path.join(out, f"bisect_{name}.png")
        fig.savefig(path, dpi=100, metadata={"Title": title})
        plt.close(fig)
        print(f"plot: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

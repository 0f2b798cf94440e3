#!/usr/bin/env python3
"""Ablation campaigns: one `locomanip bench terrain` campaign per cell of a YAML matrix, then one table.

    tools/bench/ablation.py --matrix config/ablation/paper_factors.yaml --seeds 0:10 --jobs 2 --out out/ablation
    tools/bench/ablation.py --matrix ... --out out/ablation --report        # the table only, from the folders
    tools/bench/ablation.py --matrix ... --cells paper,latency-none ...     # some cells only

Each cell runs `locomanip bench terrain <common> <cell args> --seeds S --out OUT/<cell>` (resumable: run the same
command again after an interruption; a cell whose folder is complete runs nothing). Every figure in the table comes
from the cell's own summary.json (success rate, Wilson interval, failure taxonomy, the paired McNemar test), so the
table says nothing the campaigns did not measure. OUT/ablation.md (rows = cells, columns = both controllers) and
OUT/ablation.json; each cell folder keeps its Fig. 6 (success_vs_distance.png). Exit status: 0 every cell complete,
1 some cell has missing episodes, 2 usage or matrix error.
"""
import argparse
import json
import os
import subprocess
import sys
import time

try:
    import yaml
except ImportError:  # python3-yaml (Debian)
    yaml = None

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load_matrix(path):
    if yaml is None:
        sys.exit("ablation.py: python3-yaml is missing (apt install python3-yaml)")
    with open(path) as f:
        m = yaml.safe_load(f)
    if not isinstance(m, dict) or not isinstance(m.get("cells"), list) or not m["cells"]:
        sys.exit(f"ablation.py: {path}: expected a mapping with a non-empty list 'cells'")
    names = set()
    for i, c in enumerate(m["cells"]):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str) or not isinstance(c.get("args", []), list):
            sys.exit(f"ablation.py: {path}: cells[{i}]: expected {{name: text, what: text, args: [..]}}")
        if c["name"] in names or "/" in c["name"]:
            sys.exit(f"ablation.py: {path}: cells[{i}].name '{c['name']}': duplicate or contains '/'")
        names.add(c["name"])
    if not isinstance(m.get("common", []), list):
        sys.exit(f"ablation.py: {path}: common: expected a list of arguments")
    return m


def resolve(arg, root):
    # Matrix paths are relative to the configuration root (default: this repository); options and values pass
    # unchanged.
    return os.path.join(root, arg) if str(arg).startswith("config/") else str(arg)


def run_cell(locomanip, matrix, cell, args, out_dir):
    cmd = [locomanip, "bench", "terrain", "--config", os.path.join(args.root, "config", "sim.yaml")]
    cmd += [resolve(a, args.root) for a in matrix.get("common", [])]
    cmd += [resolve(a, args.root) for a in cell.get("args", [])]
    cmd += ["--seeds", args.seeds, "--jobs", str(args.jobs), "--dds-domain-base", str(args.dds_domain_base),
            "--out", out_dir]
    if args.repeats > 1:
        cmd += ["--repeats", str(args.repeats)]
    print(f"ablation: cell {cell['name']}: {' '.join(cmd)}", file=sys.stderr, flush=True)
    t0 = time.time()
    rc = subprocess.call(cmd)
    print(f"ablation: cell {cell['name']}: exit {rc} after {time.time() - t0:.0f} s", file=sys.stderr, flush=True)
    return rc


def cell_row(cell, out_dir):
    path = os.path.join(out_dir, "summary.json")
    if not os.path.exists(path):
        return {"cell": cell["name"], "what": cell.get("what", ""), "missing": True}
    with open(path) as f:
        s = json.load(f)
    row = {"cell": cell["name"], "what": cell.get("what", ""), "world": s.get("world"), "seeds": s.get("seeds"),
           "missing_seeds": s.get("missing_seeds", ""), "controllers": {}, "paired": s.get("paired")}
    for c in s.get("controllers", []):
        row["controllers"][c["name"]] = {k: c.get(k) for k in (
            "episodes", "successes", "success_rate", "success_rate_ci95", "failures", "nmpc_solve_ms_p50")}
    return row


def pct(c):
    if not c:
        return "—"
    lo, hi = c["success_rate_ci95"]
    fails = ", ".join(f"{k} {v}" for k, v in c["failures"].items() if v)
    return (f"{c['successes']}/{c['episodes']} = {100 * c['success_rate']:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"
            + (f" ({fails})" if fails else ""))


def write_report(rows, out, matrix_path, seeds):
    lines = [f"# Ablation: {os.path.relpath(matrix_path, ROOT)}", "",
             "Success = 10 m along +x without a fall (tools/bench/README.md). Rate with the Wilson 95 % interval and",
             "the failures by kind; p = McNemar's exact test on the paired seeds (decomposition vs baseline).", "",
             "| cell | what | seeds | decomposition | kino-centroidal baseline | p (McNemar) |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("missing"):
            lines.append(f"| {r['cell']} | {r['what']} | | not run | not run | |")
            continue
        d = r["controllers"].get("decomposition")
        k = r["controllers"].get("kinocentroidal")
        p = r.get("paired")
        ptext = f"{p['mcnemar_p']:.3g}" if p else ""
        note = f" (missing {r['missing_seeds']})" if r.get("missing_seeds") else ""
        lines.append(f"| {r['cell']}{note} | {r['what']} | {r.get('seeds', '')} | {pct(d)} | {pct(k)} | {ptext} |")
    lines += ["", "Fig. 6 of each cell: `<cell>/success_vs_distance.png`."]
    with open(os.path.join(out, "ablation.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(out, "ablation.json"), "w") as f:
        json.dump({"matrix": matrix_path, "seeds": seeds, "cells": rows}, f, indent=1)
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--matrix", required=True, help="YAML matrix (config/ablation/*.yaml)")
    ap.add_argument("--seeds", default="0:10", help="the seeds of every cell (bench terrain --seeds)")
    ap.add_argument("--repeats", type=int, default=1, help="bench terrain --repeats")
    ap.add_argument("--jobs", "-j", type=int, default=2)
    ap.add_argument("--dds-domain-base", type=int, default=150)
    ap.add_argument("--out", default="out/ablation")
    ap.add_argument("--cells", default="", help="comma-separated cell names (default: all)")
    ap.add_argument("--report", action="store_true", help="only write the table from the cell folders")
    ap.add_argument("--locomanip", default=os.path.join(ROOT, "build", "bin", "locomanip"),
                    help="the front command (a snapshot of build/bin keeps a long campaign off later builds)")
    ap.add_argument("--root", default=ROOT,
                    help="the folder whose config/ the campaigns read (a snapshot keeps them off later edits)")
    args = ap.parse_args()
    matrix = load_matrix(args.matrix)
    cells = matrix["cells"]
    if args.cells:
        wanted = args.cells.split(",")
        unknown = [w for w in wanted if w not in {c["name"] for c in cells}]
        if unknown:
            sys.exit(f"ablation.py: --cells: no cell {', '.join(unknown)} in {args.matrix}")
        by_name = {c["name"]: c for c in cells}
        cells = [by_name[w] for w in wanted]  # in the order given: the most telling cells first
    os.makedirs(args.out, exist_ok=True)
    status = 0
    if not args.report:
        if not os.access(args.locomanip, os.X_OK):
            sys.exit(f"ablation.py: {args.locomanip} is missing (build the locomanip target, or --locomanip)")
        for i, cell in enumerate(cells):
            print(f"ablation: [{i + 1}/{len(cells)}] {cell['name']}", file=sys.stderr, flush=True)
            rc = run_cell(args.locomanip, matrix, cell, args, os.path.join(args.out, cell["name"]))
            if rc == 130:
                print("ablation: interrupted; the same command resumes", file=sys.stderr)
                return 130
            if rc != 0:
                status = 1
    rows = [cell_row(c, os.path.join(args.out, c["name"])) for c in matrix["cells"]]
    write_report(rows, args.out, os.path.abspath(args.matrix), args.seeds)
    if any(r.get("missing") or r.get("missing_seeds") for r in rows):
        status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())

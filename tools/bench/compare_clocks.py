#!/usr/bin/env python3
"""Lockstep vs wall clock: does the modelled world predict the real-time one? (issue #17, validation)

Reads two `locomanip bench terrain` campaign folders (or episodes.jsonl files) of the same world and seeds, one
on each clock, and prints per controller: the seeds both ran, outcome agreement, the seeds that disagree (with
each side's failure and plan-validity fraction), and the plan-validity fractions side by side (median, and the
median of the per-seed difference). With --markdown the tables are Markdown, as pasted in tools/bench/README.md.

  tools/bench/compare_clocks.py out/lockstep out/wall [--markdown]
"""
import argparse
import json
import os
import statistics
import sys


def load(path):
    if os.path.isdir(path):
        path = os.path.join(path, "episodes.jsonl")
    episodes = {}
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                e = json.loads(line)
            except json.JSONDecodeError as err:
                sys.exit(f"{path}:{number}: not JSON ({err})")
            episodes[(e["controller"], e["seed"])] = e
    return path, episodes


def outcome(e):
    if e.get("success"):
        return "success"
    where = f" at x = {e['failure_x_m']:.2f} m" if e.get("failure_x_m") is not None else ""
    return f"{e.get('failure') or 'short'}{where}"


def speed(e):
    """The wall episode's solve time and, where recorded, the host's speed as the solver met it."""
    text = f"{e['nmpc_solve_ms_p50']:.2f} ms" if e.get("nmpc_solve_ms_p50") is not None else "n/a"
    per_iteration = e.get("nmpc_ms_per_iteration_p50")
    if per_iteration is not None:
        text += f", {per_iteration:.2f} ms/iteration, iterations {e.get('nmpc_iteration_counts') or 'n/a'}"
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("lockstep")
    ap.add_argument("wall")
    ap.add_argument("--markdown", action="store_true")
    a = ap.parse_args()
    lp, lock = load(a.lockstep)
    wp, wall = load(a.wall)
    for name, eps, clock in ((lp, lock, "lockstep"), (wp, wall, "wall")):
        clocks = {e.get("clock", "lockstep") for e in eps.values()}
        if clocks != {clock}:
            sys.exit(f"{name}: expected {clock}-clock episodes, found {sorted(clocks)}")
    worlds = {e.get("world") for e in list(lock.values()) + list(wall.values())}
    if len(worlds) != 1:
        sys.exit(f"the two campaigns ran different worlds: {sorted(map(str, worlds))}")
    controllers = sorted({c for c, _ in lock} & {c for c, _ in wall})
    if not controllers:
        sys.exit("no controller ran on both clocks")
    print(f"world {worlds.pop()}: lockstep {lp} vs wall {wp}")
    rows = []
    for c in controllers:
        seeds = sorted({s for cc, s in lock if cc == c} & {s for cc, s in wall if cc == c})
        agree = [s for s in seeds if lock[(c, s)]["success"] == wall[(c, s)]["success"]]
        ls = sum(lock[(c, s)]["success"] for s in seeds)
        ws = sum(wall[(c, s)]["success"] for s in seeds)
        vl = [lock[(c, s)]["nmpc_valid_fraction"] for s in seeds]
        vw = [wall[(c, s)]["nmpc_valid_fraction"] for s in seeds]
        dv = [w - l for l, w in zip(vl, vw)]
        rows.append((c, len(seeds), ls, ws, len(agree), statistics.median(vl), statistics.median(vw),
                     statistics.median(dv)))
        if a.markdown:
            print(f"\n{c}: disagreements")
            print("| seed | lockstep | wall | valid plans lockstep / wall | wall solve p50, ms per iteration, "
                  "iterations |\n|---|---|---|---|---|")
        else:
            print(f"\n{c}: seeds that disagree")
        for s in seeds:
            if s in agree:
                continue
            l, w = lock[(c, s)], wall[(c, s)]
            cells = (s, outcome(l), outcome(w), f"{l['nmpc_valid_fraction']:.3f} / {w['nmpc_valid_fraction']:.3f}",
                     speed(w))
            print(("| %s | %s | %s | %s | %s |" if a.markdown else
                   "  seed %s: lockstep %s, wall %s, valid %s; wall %s") % cells)
    head = ("controller", "seeds", "lockstep success", "wall success", "agree", "valid p50 lockstep",
            "valid p50 wall", "p50 of (wall - lockstep)")
    print()
    if a.markdown:
        print("| " + " | ".join(head) + " |\n|" + "---|" * len(head))
    for c, n, ls, ws, ag, ml, mw, md in rows:
        cells = (c, n, f"{ls}/{n}", f"{ws}/{n}", f"{ag}/{n}", f"{ml:.3f}", f"{mw:.3f}", f"{md:+.3f}")
        print(("| " + " | ".join(map(str, cells)) + " |") if a.markdown else "  ".join(map(str, cells)))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""The arm's rotor inertia sweep (issue #17, point 3): how both controllers depend on the armature.

No public source gives the Kinova Gen2 actuators' reflected rotor inertia (config/worlds/README.md: derived 0.02 /
0.005 kg m^2, swept x0.25 ... x2.5). For each scale this writes a world file derived from the realistic one into
OUT/worlds/ and runs `locomanip bench terrain` on it (a campaign folder per scale, resumable: run the same command
again). Two modes:
  mismatch    the arm as built has armature x scale, the controllers keep the nominal model (model_armature):
              what hardware does, where the value is identified, not known;
  consistent  plant and controllers both use armature x scale.
At the end it prints one table row per scale and controller (successes, Wilson 95 % interval) and writes
OUT/<mode>_sweep.json.

  tools/bench/armature_sweep.py --seeds 0:10 --scales 0.25,1,2.5 --mode mismatch --jobs 2 --out out/armature
"""
import argparse
import json
import os
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ARMATURE_LINE = re.compile(r"^(\s*)armature:\s*\[([^\]]*)\](.*)$")


def derived_world(base_text, scale, mode):
    """The realistic world's text with the arm's armature scaled (and the nominal model kept, in mismatch)."""
    out, nominal = [], None
    for line in base_text.splitlines():
        m = ARMATURE_LINE.match(line)
        if m and nominal is None:
            nominal = [float(v) for v in m.group(2).split(",")]
            scaled = ", ".join("%.6g" % (v * scale) for v in nominal)
            out.append("%sarmature: [%s]  # x%g of the nominal (armature_sweep.py)" % (m.group(1), scaled, scale))
            if mode == "mismatch":
                kept = ", ".join("%.6g" % v for v in nominal)
                out.append("%smodel_armature: [%s]  # the controllers keep the nominal model" % (m.group(1), kept))
            continue
        if line.startswith("name:"):
            line = "name: realistic-armature-%s-x%g" % (mode, scale)
        out.append(line)
    if nominal is None:
        sys.exit("armature_sweep.py: the base world has no actuators.arm.armature line")
    return "\n".join(out) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seeds", default="0:10")
    p.add_argument("--scales", default="0.25,1,2.5")
    p.add_argument("--mode", choices=["mismatch", "consistent"], default="mismatch")
    p.add_argument("--controller", default="both")
    p.add_argument("--jobs", default="2")
    p.add_argument("--dds-domain-base", default="120")
    p.add_argument("--out", default="out/armature")
    p.add_argument("--base-world", default=os.path.join(REPO, "config/worlds/realistic.yaml"))
    p.add_argument("--locomanip", default=os.path.join(REPO, "build/bin/locomanip"))
    a = p.parse_args()
    scales = [float(s) for s in a.scales.split(",")]
    os.makedirs(os.path.join(a.out, "worlds"), exist_ok=True)
    base = open(a.base_world).read()
    rows = []
    for scale in scales:
        world = os.path.abspath(os.path.join(a.out, "worlds", "armature_%s_x%g.yaml" % (a.mode, scale)))
        with open(world, "w") as f:
            f.write(derived_world(base, scale, a.mode))
        folder = os.path.join(a.out, "%s_x%g" % (a.mode, scale))
        cmd = [a.locomanip, "bench", "terrain", "--world", world, "--seeds", a.seeds, "--controller", a.controller,
               "-j", a.jobs, "--dds-domain-base", a.dds_domain_base, "--out", folder, "--no-plot"]
        print("armature_sweep.py: x%g (%s): %s" % (scale, a.mode, " ".join(cmd)), file=sys.stderr, flush=True)
        rc = subprocess.call(cmd)
        if rc not in (0, 1):
            sys.exit("armature_sweep.py: bench terrain exited %d at x%g" % (rc, scale))
        summary = json.load(open(os.path.join(folder, "summary.json")))
        for c in summary["controllers"]:
            rows.append({"scale": scale, "mode": a.mode, "controller": c["name"], "episodes": c["episodes"],
                         "successes": c["successes"], "success_rate": c["success_rate"],
                         "ci95": c["success_rate_ci95"], "failures": c["failures"], "folder": folder})
    with open(os.path.join(a.out, "%s_sweep.json" % a.mode), "w") as f:
        json.dump(rows, f, indent=1)
    print("| armature scale (%s) | controller | crossed | Wilson 95 %% |" % a.mode)
    print("|---|---|---|---|")
    for r in rows:
        print("| x%g | %s | %d / %d | [%.1f, %.1f] %% |" % (r["scale"], r["controller"], r["successes"], r["episodes"],
                                                        100 * r["ci95"][0], 100 * r["ci95"][1]))


if __name__ == "__main__":
    main()

#!/usr/bin/python3
"""Per-episode table of a `bench terrain --kill` or `--stop` campaign folder: the fault's time (and a stop's
duration), its gait phase (trot start 3 s, period 0.4 s), the lowest trunk height and largest tilt from the fault
to 3 s after it ends, the WBC modes logged after it, success.

  tools/bench/kill_table.py out/s12-wall-kill-0-20
  tools/bench/kill_table.py out/s17-wall-stop-nmpc
"""
import csv
import json
import os
import sys

MODES = ['plan-hold', 'settling', 'safe-stance', 'damping', 'standing-up', 'tracking']


def fault_of(run_summary):
    """(time sent, duration): a kill lasts 0 s; (nan, 0) when nothing was sent."""
    for k in run_summary.get('kills', []):
        if k.get('sent'):
            return k['sent_at_s'], 0.0
    for s in run_summary.get('stops', []):
        if s.get('sent'):
            return s['sent_at_s'], s['for_s']
    return float('nan'), 0.0


def main(out):
    rows = []
    for line in open(os.path.join(out, 'episodes.jsonl')):
        e = json.loads(line)
        rd = os.path.join(out, e['run_dir'])
        rs = json.load(open(os.path.join(rd, 'run_summary.json')))
        t, dur = fault_of(rs)
        phase = ((t - 3.0) % 0.4) / 0.4 if t == t else float('nan')
        zmin, tilt = 9.0, 0.0
        with open(os.path.join(rd, 'series.csv')) as f:
            for s in csv.DictReader(f):
                ts = float(s['t'])
                if t <= ts <= t + dur + 3.0:
                    zmin = min(zmin, float(s['z']))
                    tilt = max(tilt, abs(float(s['roll'])), abs(float(s['pitch'])))
        # The modes after the first plan-hold (the WBC's first reaction to a lost plan), whatever the clock.
        log = open(os.path.join(rd, 'stack.log')).read()
        changes = [ln.split(' controller: ', 1)[1].split(' [', 1)[0] for ln in log.splitlines()
                   if ' controller: ' in ln and ln.split(' controller: ', 1)[1].split(' [', 1)[0] in MODES]
        first_hold = changes.index('plan-hold') if 'plan-hold' in changes else len(changes)
        after = changes[first_hold:]
        rows.append((e['seed'], t, dur, phase, e['success'], e.get('failure_reason') or '', zmin, tilt,
                     '>'.join(after)))
    rows.sort()
    print('seed  fault_t  dur_s  phase  success  z_min  tilt_max  wbc modes from the first plan-hold   failure')
    for r in rows:
        print('%4d  %7.2f  %5.2f  %5.2f  %-7s  %5.3f  %8.3f  %-36s %s' % (r[0], r[1], r[2], r[3], r[4], r[6], r[7],
                                                                      r[8][:36], r[5][:50]))
    print('crossed %d / %d; no fall from the fault to 3 s after it (z > 0.12 m, tilt < 0.8 rad): %d' %
          (sum(r[4] for r in rows), len(rows), sum(1 for r in rows if r[6] > 0.12 and r[7] < 0.8)))


if __name__ == '__main__':
    main(sys.argv[1])

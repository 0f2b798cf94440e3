#!/usr/bin/python3
"""Per-episode table of a `bench terrain --kill` campaign folder: kill time, gait phase (trot start 3 s, period
0.4 s), lowest trunk height and largest tilt in the 3 s after the kill, the WBC modes logged after it, success.

  tools/bench/kill_table.py out/s12-wall-kill-0-20
"""
import json, sys, os, csv, glob
out = sys.argv[1]
rows = []
for line in open(os.path.join(out, 'episodes.jsonl')):
    e = json.loads(line)
    rd = os.path.join(out, e['run_dir'])
    rs = json.load(open(os.path.join(rd, 'run_summary.json')))
    k = rs.get('kills', [{}])[0]
    t = k.get('sent_at_s', float('nan'))
    phase = ((t - 3.0) % 0.4) / 0.4 if t == t else float('nan')
    zmin = 9; tilt = 0
    with open(os.path.join(rd, 'series.csv')) as f:
        r = csv.DictReader(f)
        for s in r:
            ts = float(s['t'])
            if t <= ts <= t + 3.0:
                zmin = min(zmin, float(s['z'])); tilt = max(tilt, abs(float(s['roll'])), abs(float(s['pitch'])))
    log = open(os.path.join(rd, 'stack.log')).read()
    i = log.find('killed by signal 9')
    after = log[i:] if i >= 0 else ''
    modes = [m for m in ['controller: settling', 'controller: safe-stance', 'controller: tracking'] if m in after]
    rows.append((e['seed'], t, phase, e['success'], e.get('failure_reason') or '', zmin, tilt, ','.join(x.split(': ')[1] for x in modes)))
rows.sort()
print('seed  kill_t  phase  success  z_min(3s)  tilt_max(3s)  wbc modes after the kill  failure')
for r in rows:
    print('%4d  %6.2f  %5.2f  %-7s  %9.3f  %12.3f  %-26s %s' % (r[0], r[1], r[2], r[3], r[5], r[6], r[7], r[4][:60]))
print('crossed %d / %d; no fall within 3 s of the kill: %d' % (sum(r[3] for r in rows), len(rows), sum(1 for r in rows if r[5] > 0.12 and r[6] < 0.8)))

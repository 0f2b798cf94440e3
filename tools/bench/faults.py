#!@LOCOMANIP_PLOT_PYTHON@
"""locomanip bench faults: the fault matrix of issue #19, on the wall clock, during a trot over blocks.

Each case is one `locomanip run --clock wall` of the decomposition stack (config/sim.yaml, the realistic world,
trot_blocks, recorded), with one fault injected while it trots:
  kill-P       SIGKILL of process P
  stop-P       SIGSTOP of process P for 1 s, then SIGCONT
  cut-dds      the simulator's LowState link cut both ways (world key sensors.lowstate_link.outage_s)
  cut-can      the arm's CAN link cut both ways (sensors.arm_link.outage_s)
  foreign      a second rt/lowcmd writer on the stack's DDS domain (go2_dds_echo --mode commander)
  damp-stopped `locomanip damp` while the supervisor is SIGSTOPped (the e-stop latch path)

Each case has a defined state (the safety design of daemon/README.md): DAMPING for the robot's link or the Go2
driver, SETTLING (then DAMPING) where the leg chain still works, the WBC's plan-hold (then its own settle, and
tracking again after the restart) for the NMPC, nothing for teleop, the drivers' e-stop gate for `damp` without a
supervisor. From the recording it measures the time from the fault to that state: the supervisor's mode (what
`locomanip health` shows), and the Go2 driver's output gate (what the robot gets), whichever comes last; the mode
and reason shown; whether the robot fell (a damped robot lies down by design: `fall_expected`); whether the
black box was written; and the trunk's largest sinking speed (the settle path lowers the robot where the leg chain
still works, so "fell" there is a lie-down at about 0.3 m/s, not a collapse).

  locomanip bench faults [--only NAME ...] [--repeats N] [--out DIR] [--json] [--dds-domain N] [--robot-bounds]
                         [--list]

With --repeats N every case runs N times (DIR/<case>/r<k>/), so that the goal's p99 is a p99: the summary gives
per case how many runs reached the state and the times' p50 / max, and over every run of the cases the supervisor
detects (SIGKILL, SIGSTOP of a stack process, the DDS link cut: `detected_by: supervisor`) the pooled p50 / p99 /
max. The other cases have their own documented bounds: the arm driver's link-lost bound for cut-can, the foreign
commander watch's poll for foreign.

Writes DIR/faults.json ({cases: [{name, repeat, defined_state, detected_by, reached, ms_to_defined_state, fell,
...}], per_case: [...], supervisor_detected_ms: {n, p50, p99, max}}), DIR/faults.md and DIR/faults.png; exit 0 when every case reached its defined state, 1 otherwise, 2 on bad usage. Needs a quiet
machine: a loaded one delays every process, and the times measure the load.
"""
import argparse
import csv
import glob
import json
import os
import signal
import subprocess
import sys
import time

BIN = os.path.dirname(os.path.realpath(__file__))
LOCOMANIP = os.path.join(BIN, 'locomanip')
LOG_TOOL = os.path.join(BIN, 'locomanip-log')
ECHO = os.path.join(BIN, 'go2_dds_echo')
BLACK_BOX_DIR = '/tmp/locomanip-blackbox'  # config/sim.yaml's default (daemon/supervisor/deployment_config.hpp)
FAULT_AFTER_RUNNING_S = 7.0  # the trot is under way over the blocks by then
RUN_S = 14.0
STOP_S = 1.0
# A cut link: from simulated time FAULT_AFTER_RUNNING_S + 1.5 s (the simulator starts about that much before
# RUNNING) to beyond the run, so the cable stays cut.
CUT_FROM_S = FAULT_AFTER_RUNNING_S + 1.5
# --robot-bounds: config/robot.yaml's key-channel bound (20 ms) and arm link-lost bound (50 ms) instead of
# config/sim.yaml's 100 ms, with the robot's real-time settings (SCHED_FIFO priorities, mlockall: the preset
# config/presets/robot_rt.yaml, held to robot.yaml by a test), which the tighter bounds need on a VM that stalls
# normal-priority processes for milliseconds.
ROBOT_BOUNDS_VARS = ['--var', 'key_channel_ms=20', '--var', 'link_lost_ms=50', '--preset', 'robot_rt']
SAFETY_MODES = {0: 'STARTING', 1: 'STANDBY', 2: 'ARMED', 3: 'RUNNING', 4: 'FAULT', 5: 'DAMPING', 6: 'STOPPED',
                7: 'SETTLING'}


def case_table():
    """name → (kind, target, defined state). The defined state names what is measured (see the module doc)."""
    cases = {}
    for p, defined in [('go2-driver', 'DAMPING'), ('kinova-driver', 'SETTLING'), ('estimator', 'SETTLING'),
                       ('controller', 'SETTLING'), ('nmpc', 'plan-hold'), ('teleop', 'RUNNING')]:
        cases['kill-' + p] = ('kill', p, defined)
        cases['stop-' + p] = ('stop', p, defined)
    cases['cut-dds'] = ('cut', 'lowstate_link', 'DAMPING')
    cases['cut-can'] = ('cut', 'arm_link', 'SETTLING')
    cases['foreign'] = ('foreign', None, 'DAMPING')
    cases['damp-stopped'] = ('damp-stopped', None, 'e-stop')
    return cases


def detected_by(name):
    """Who notices the fault first: the supervisor (heartbeats, key channels), a driver's own bound, the WBC (the
    NMPC's plan ages), or nobody (teleop: no state change is due)."""
    kind, target, _ = case_table()[name]
    if kind in ('kill', 'stop'):
        return {'nmpc': 'WBC (plan age)', 'teleop': 'none'}.get(target, 'supervisor')
    return {'cut-dds': 'supervisor', 'cut-can': 'arm driver (link-lost bound)',
            'foreign': 'foreign commander watch (100 ms poll)', 'damp-stopped': 'drivers (e-stop latch)'}[name]


def percentile(values, q):
    """Nearest-rank percentile (the value at rank ceil(q/100 * n)): for 45 runs the p99 is the largest."""
    v = sorted(values)
    return v[max(0, min(len(v) - 1, -(-int(q * len(v)) // 100) - 1))] if v else None


def aggregate(results):
    """Per case: runs, reached, ms p50 / max; pooled over the supervisor-detected runs: p50 / p99 / max."""
    per_case, order = {}, []
    for r in results:
        if r['name'] not in per_case:
            order.append(r['name'])
            per_case[r['name']] = []
        per_case[r['name']].append(r)
    rows = []
    for n in order:
        runs = per_case[n]
        ms = [r['ms_to_defined_state'] for r in runs if r['ms_to_defined_state'] is not None]
        descent = [r['max_descent_mps'] for r in runs if r.get('max_descent_mps') is not None]
        rows.append({'name': n, 'runs': len(runs), 'reached': sum(r['reached'] for r in runs),
                     'fell': sum(bool(r['fell']) for r in runs), 'ms_p50': percentile(ms, 50),
                     'ms_max': max(ms) if ms else None, 'detected_by': detected_by(n),
                     'max_descent_mps': max(descent) if descent else None})
    pooled = [r['ms_to_defined_state'] for r in results
              if r['detected_by'] == 'supervisor' and r['ms_to_defined_state'] is not None]
    return rows, {'n': len(pooled), 'p50': percentile(pooled, 50), 'p99': percentile(pooled, 99),
                  'max': max(pooled) if pooled else None}


def health(stack):
    r = subprocess.run([LOCOMANIP, 'health', '--stack', stack, '--json'], capture_output=True, text=True)
    try:
        return json.loads(r.stdout)
    except json.JSONDecodeError:
        return None


def pid_of(snapshot, name):
    if name == 'supervisor':
        return snapshot['supervisor']['pid']
    for p in snapshot['processes']:
        if p['name'] == name:
            return p['pid']
    return None


def export(rec, channel, out_csv):
    r = subprocess.run([LOG_TOOL, 'export', rec, '--channel', channel, '--csv', out_csv], capture_output=True,
                       text=True)
    if r.returncode != 0:
        return []
    with open(out_csv) as f:
        return list(csv.DictReader(f))


class Injector:
    """Injects the case's fault into a running stack; `at_ns` is CLOCK_MONOTONIC at the injection (the stack's
    wall clock), `notes` what the injection itself measured."""

    def __init__(self, kind, target, stack, domain, out):
        self.kind, self.target, self.stack, self.domain, self.out = kind, target, stack, domain, out
        self.at_ns, self.notes, self.children = None, {}, []

    def inject(self, snapshot):
        now = time.monotonic_ns
        if self.kind in ('kill', 'stop'):
            pid = pid_of(snapshot, self.target)
            if not pid:
                raise RuntimeError('no pid for ' + self.target)
            self.at_ns = now()
            os.kill(pid, signal.SIGKILL if self.kind == 'kill' else signal.SIGSTOP)
            if self.kind == 'stop':
                time.sleep(STOP_S)
                os.kill(pid, signal.SIGCONT)
        elif self.kind == 'foreign':
            self.at_ns = now()
            self.children.append(subprocess.Popen(
                [ECHO, '--domain', str(self.domain), '--iface', 'lo', '--mode', 'commander', '--seconds', '30'],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        elif self.kind == 'damp-stopped':
            sup = pid_of(snapshot, 'supervisor')
            os.kill(sup, signal.SIGSTOP)
            self.at_ns = now()
            r = subprocess.run([LOCOMANIP, 'damp', '--stack', self.stack], capture_output=True, text=True)
            self.notes['damp_return_ms'] = round((now() - self.at_ns) / 1e6, 1)
            self.notes['damp_exit_code'] = r.returncode
            time.sleep(1.0)
            os.kill(sup, signal.SIGCONT)
        # 'cut' is in the world (outage_s); its instant is found in the recording

    def close(self):
        for c in self.children:
            c.kill()
            c.wait()


def run_case(name, kind, target, args, domain, repeat=0):
    out = os.path.join(args.out, name) if args.repeats == 1 else os.path.join(args.out, name, 'r%d' % repeat)
    os.makedirs(out, exist_ok=True)
    stack = 'fb' + name.replace('-', '')[:12]
    rec = os.path.join(out, 'rec.mcap')
    cmd = [LOCOMANIP, 'run', '--clock', 'wall', '--world', 'realistic', '--duration', str(RUN_S), '--seed',
           str(args.seed), '--stack', stack, '--out', out, '--record', rec, '--var', 'dds_domain=%d' % domain]
    if args.robot_bounds:
        cmd += ROBOT_BOUNDS_VARS
    if kind == 'cut':
        cmd += ['--world-set', 'sensors.%s.outage_s=[%g, %g]' % (target, CUT_FROM_S, CUT_FROM_S + 60)]
    for old in glob.glob(os.path.join(BLACK_BOX_DIR, 'blackbox-%s-*.mcap' % stack)):
        os.remove(old)
    log = open(os.path.join(out, 'bench.log'), 'w')
    run = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
    injector = Injector(kind, target, stack, domain, out)
    running_at = None
    try:
        while run.poll() is None:
            time.sleep(0.05)
            snap = health(stack)
            if not snap or not snap.get('running'):
                continue
            if running_at is None and snap['mode'] and snap['mode']['name'] == 'RUNNING':
                running_at = time.monotonic()
            if running_at and injector.at_ns is None and kind != 'cut' and \
                    time.monotonic() - running_at >= FAULT_AFTER_RUNNING_S:
                injector.inject(snap)
        run.wait()
    finally:
        injector.close()
        log.close()
    res = analyse(name, kind, target, out, rec, stack, injector)
    res['repeat'] = repeat
    return res


def max_descent_mps(series_csv, after_s=4.0, window_s=0.1):
    """The trunk's largest sinking speed (m/s) over any window_s of the simulator's series after after_s (the
    stand-up is over): the settle path lowers the robot at about 0.3 m/s, a damped robot drops at 0.5-0.8."""
    try:
        with open(series_csv) as f:
            rows = [(float(r['t']), float(r['z'])) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError):
        return None
    best, j = 0.0, 0
    for i, (t, z) in enumerate(rows):
        if t < after_s:
            continue
        j = max(j, i)
        while j < len(rows) and rows[j][0] - t < window_s:
            j += 1
        if j < len(rows):
            best = max(best, (z - rows[j][1]) / (rows[j][0] - t))
    return round(best, 3)


def first_after(rows, t_ns, pred):
    for r in rows:
        if int(r['header.stamp_ns']) >= t_ns and pred(r):
            return r
    return None


def analyse(name, kind, target, out, rec, stack, injector):
    defined = case_table()[name][2]
    res = {'name': name, 'defined_state': defined, 'detected_by': detected_by(name), 'reached': False, 'ms_to_defined_state': None, 'fell': None,
           'mode_shown': None, 'reason_shown': None, 'black_box': False}
    res.update(injector.notes)
    summary_path = os.path.join(out, 'summary.json')
    if os.path.exists(summary_path):
        s = json.load(open(summary_path))
        robot = s.get('robot', s)
        res['fell'] = bool(robot.get('fell'))
    res['black_box'] = bool(glob.glob(os.path.join(BLACK_BOX_DIR, 'blackbox-%s-*.mcap' % stack)))
    res['max_descent_mps'] = max_descent_mps(os.path.join(out, 'series.csv'))
    if not os.path.exists(rec):
        res['error'] = 'no recording'
        return res
    status = export(rec, 'supervisor.status', os.path.join(out, 'status.csv'))
    driver = export(rec, 'log.go2-driver', os.path.join(out, 'log_go2.csv'))
    wbc = export(rec, 'log.controller', os.path.join(out, 'log_controller.csv'))
    fault_ns = injector.at_ns
    if kind == 'cut':
        # The cut's instant on the stack's clock: when the recorder took the simulator's first step at or after
        # the outage's start (sim.truth is stamped in simulated time; the recorder's publish time is the wall
        # clock, within its 1 ms poll).
        truth = export(rec, 'sim.truth', os.path.join(out, 'truth.csv'))
        first = next((r for r in truth if float(r['sim_time_s']) >= CUT_FROM_S), None)
        fault_ns = int(first['publish_time_ns']) if first else None
    if fault_ns is None:
        res['error'] = 'the fault was not injected'
        return res
    res['fault_at_ns'] = fault_ns
    mode_code = {v: k for k, v in SAFETY_MODES.items()}
    t_mode = t_gate = None
    if defined in ('DAMPING', 'SETTLING'):
        m = first_after(status, fault_ns, lambda r: int(r['mode']) == mode_code[defined])
        t_mode = int(m['header.stamp_ns']) if m else None
        # The Go2 driver's gate: leaves `pass` for the settle, or for any damping reason.
        want = (lambda r: r['text'] == 'settle') if defined == 'SETTLING' else (lambda r: r['text'] not in (
            'pass', 'settle'))
        g = first_after(driver, fault_ns, want)
        t_gate = int(g['header.stamp_ns']) if g else None
        if name in ('kill-go2-driver', 'stop-go2-driver'):
            t_gate = t_mode  # the driver itself is gone: the robot's own command watchdog damps it
        res['reached'] = t_mode is not None and t_gate is not None
        if res['reached']:
            res['ms_to_defined_state'] = round((max(t_mode, t_gate) - fault_ns) / 1e6, 1)
            res['ms_to_mode'] = round((t_mode - fault_ns) / 1e6, 1)
            res['ms_to_driver_gate'] = round((t_gate - fault_ns) / 1e6, 1)
    elif defined == 'plan-hold':
        h = first_after(wbc, fault_ns, lambda r: r['text'] == 'plan-hold')
        later = [r['text'] for r in wbc if int(r['header.stamp_ns']) >= fault_ns and r['text'] in (
            'plan-hold', 'settling', 'tracking', 'safe-stance')]
        res['wbc_modes_after'] = later
        res['reached'] = h is not None and not res['fell'] and 'safe-stance' not in later
        if h:
            res['ms_to_defined_state'] = round((int(h['header.stamp_ns']) - fault_ns) / 1e6, 1)
    elif defined == 'RUNNING':
        # Any mode but RUNNING after the fault, except STOPPED: the run's own end stops the stack.
        changed = first_after(status, fault_ns, lambda r: int(r['mode']) not in (3, 6))
        res['reached'] = changed is None and not res['fell']
        res['ms_to_defined_state'] = 0.0 if res['reached'] else None
    elif defined == 'e-stop':
        g = first_after(driver, fault_ns, lambda r: r['text'] == 'e-stop')
        res['reached'] = g is not None and injector.notes.get('damp_return_ms', 1e9) <= 200
        if g:
            res['ms_to_defined_state'] = round((int(g['header.stamp_ns']) - fault_ns) / 1e6, 1)
    last = first_after(status, fault_ns + 500_000_000, lambda r: True) or (status[-1] if status else None)
    if last:
        res['mode_shown'] = SAFETY_MODES.get(int(last['mode']), last['mode'])
        res['reason_shown'] = last['reason']
    res['fall_expected'] = defined == 'DAMPING' or defined == 'SETTLING'
    return res


def report(results, out, per_case=None, pooled=None):
    lines = ['| case | defined state | reached | ms to it | mode shown (0.5 s after) | reason | fell | black box |',
             '|---|---|---|---|---|---|---|---|']
    if per_case and any(c['runs'] > 1 for c in per_case):
        lines = ['| case | defined state | detected by | reached | ms p50 / max | fell | trunk sinking, max m/s |',
                 '|---|---|---|---|---|---|---|']
        for c in per_case:
            ms = '-' if c['ms_p50'] is None else '%.0f / %.0f' % (c['ms_p50'], c['ms_max'])
            defined = next(r['defined_state'] for r in results if r['name'] == c['name'])
            sink = '-' if c['max_descent_mps'] is None else '%.2f' % c['max_descent_mps']
            lines.append('| %s | %s | %s | %d / %d | %s | %d | %s |' % (
                c['name'], defined, c['detected_by'], c['reached'], c['runs'], ms, c['fell'], sink))
        if pooled and pooled['n']:
            lines.append('')
            lines.append('Supervisor-detected faults, every run pooled: n = %d, ms p50 %.0f, p99 %.0f, max %.0f.' % (
                pooled['n'], pooled['p50'], pooled['p99'], pooled['max']))
        results = []  # the per-run table is in faults.json
    for r in results:
        ms = '%.0f' % r['ms_to_defined_state'] if r['ms_to_defined_state'] is not None else '-'
        if 'ms_to_mode' in r:
            ms += ' (mode %.0f, gate %.0f)' % (r['ms_to_mode'], r['ms_to_driver_gate'])
        if 'damp_return_ms' in r:
            ms += ' (damp returned in %.0f)' % r['damp_return_ms']
        lines.append('| %s | %s | %s | %s | %s | %s | %s | %s |' % (
            r['name'], r['defined_state'], 'yes' if r['reached'] else 'NO', ms, r['mode_shown'],
            (r['reason_shown'] or '')[:70], r['fell'], 'yes' if r['black_box'] else 'no'))
    table = '\n'.join(lines) + '\n'
    with open(os.path.join(out, 'faults.md'), 'w') as f:
        f.write(table)
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
        named = [r for r in results if r['ms_to_defined_state'] is not None]
        fig, ax = plt.subplots(figsize=(7, 0.35 * len(named) + 1.2))
        ax.barh([r['name'] for r in named], [r['ms_to_defined_state'] for r in named],
                color=['tab:green' if r['reached'] else 'tab:red' for r in named])
        ax.set_xlabel('ms from the fault to the defined state (wall clock)')
        ax.invert_yaxis()
        fig.tight_layout()
        fig.savefig(os.path.join(out, 'faults.png'), dpi=110)
    except ImportError:
        pass
    return table


def main():
    cases = case_table()
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--only', nargs='+', metavar='NAME', help='run only these cases (--list names them)')
    ap.add_argument('--out', default='out/faults')
    ap.add_argument('--json', action='store_true', help='print the JSON instead of the table')
    ap.add_argument('--dds-domain', type=int, default=212, help='the stack\'s DDS domain (one case at a time)')
    ap.add_argument('--seed', type=int, default=0, help='the block terrain\'s seed')
    ap.add_argument('--robot-bounds', action='store_true',
                    help='the robot\'s 20 ms key-channel and 50 ms arm-link bounds, with its real-time settings')
    ap.add_argument('--repeats', type=int, default=1, metavar='N', help='run every case N times (default 1)')
    ap.add_argument('--list', action='store_true')
    args = ap.parse_args()
    if args.repeats < 1:
        print('locomanip bench faults: --repeats must be >= 1, got %d' % args.repeats, file=sys.stderr)
        return 2
    if args.list:
        for n, (kind, target, defined) in cases.items():
            print('%-22s %-13s defined state: %s' % (n, kind, defined))
        return 0
    names = args.only or list(cases)
    unknown = [n for n in names if n not in cases]
    if unknown:
        print('locomanip bench faults: unknown case %s (--list names them)' % ', '.join(unknown), file=sys.stderr)
        return 2
    if 'foreign' in names and not os.access(ECHO, os.X_OK):
        print('locomanip bench faults: case foreign needs %s (built with the tests)' % ECHO, file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    results, started = [], time.monotonic()
    runs = [(n, k) for k in range(args.repeats) for n in names]  # repeat by repeat: a stop leaves every case seen
    for i, (n, k) in enumerate(runs):
        kind, target, _ = cases[n]
        eta = '' if i == 0 else ', ETA %.0f s' % ((time.monotonic() - started) / i * (len(runs) - i))
        rep = '' if args.repeats == 1 else ' (repeat %d)' % k
        print('[%d/%d] %s%s%s' % (i + 1, len(runs), n, rep, eta), file=sys.stderr, flush=True)
        results.append(run_case(n, kind, target, args, args.dds_domain, k))
    per_case, pooled = aggregate(results)
    doc = {'clock': 'wall', 'world': 'realistic', 'scenario': 'trot_blocks', 'seed': args.seed,
           'bounds': 'robot (key channels 20 ms, arm link 50 ms, SCHED_FIFO)' if args.robot_bounds else
           'simulation (key channels 100 ms, arm link 100 ms)',
           'fault_after_running_s': FAULT_AFTER_RUNNING_S, 'repeats': args.repeats, 'cases': results,
           'per_case': per_case, 'supervisor_detected_ms': pooled,
           'reached': sum(r['reached'] for r in results), 'total': len(results)}
    with open(os.path.join(args.out, 'faults.json'), 'w') as f:
        json.dump(doc, f, indent=1)
    table = report(results, args.out, per_case, pooled)
    print(json.dumps(doc) if args.json else table + '\n%d / %d runs reached their defined state (%s)' % (
        doc['reached'], doc['total'], os.path.join(args.out, 'faults.json')))
    return 0 if doc['reached'] == doc['total'] else 1


if __name__ == '__main__':
    sys.exit(main())

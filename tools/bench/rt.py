#!@LOCOMANIP_PLOT_PYTHON@
"""locomanip bench rt: real time under load (issue #22), on the wall clock, with the robot's real-time settings.

One `locomanip run --clock wall` of the decomposition stack trots a 1 m circle on flat ground in the realistic
world for --duration seconds (default 600; --quick: 30) while
  stress-ng  loads the machine: CPU (--cpu), memory (--vm) and I/O (--hdd) stressors at normal priority;
  cyclictest runs on the same CPUs at the controller's SCHED_FIFO priority: the machine's own reference, i.e. the
             wake-up latency any real-time thread gets here.
The stack runs with config/robot.yaml's settings, passed to config/sim.yaml's variables: SCHED_FIFO (drivers 90,
estimator 85, controller 80, supervisor 50, NMPC 45, teleop 40; the simulator, which stands in for the robot and
would not share the robot's computer, 95) and mlockall, where permitted (the JSON says whether they were).

Every process of the stack writes its whole-run timing at exit (LOCOMANIP_TIMING_DIR, daemon/runtime/
timing_record.hpp): wake-up lateness and cycle-time histograms, the cycles that missed their period and when. The
Go2 driver adds the LowState → LowCmd latency through the chain driver → estimator → WBC → driver
(drivers/go2/answer_latency.hpp), the WBC the NMPC plan's age at use.

  locomanip bench rt [--duration S | --quick] [--out DIR] [--json] [--dds-domain N] [--no-stress] [--no-rt]
                     [--stressors cpu,vm,hdd]

--stressors picks the load's classes (default all three): a run with `cpu` alone against one with `vm,hdd` tells
which kind of load causes a class of misses (memory and I/O stall a VM in ways a busy CPU does not).

Writes DIR/rt.json (per process p99_wake_us, misses, cycles, ...; end_to_end_us_p99; cyclictest_p99_us; fell;
goals), DIR/rt.md and DIR/rt.png (wake-up and end-to-end histograms, misses over time). Exit 0 when the run
completed (whether the goals are met is in the JSON), 1 when it did not, 2 on bad usage or a missing tool.
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

BIN = os.path.dirname(os.path.realpath(__file__))
LOCOMANIP = os.path.join(BIN, 'locomanip')
# config/robot.yaml's priorities and mlockall (config/presets/robot_rt.yaml, held to robot.yaml by a test); the
# simulator (the robot's stand-in) above everything of ours.
RT_PRESET = 'robot_rt'
CYCLICTEST_PRIORITY = 80  # the controller's: the latency a thread of that class gets on this machine
REALTIME_PROCESSES = ['go2-driver', 'kinova-driver', 'estimator', 'controller']  # the 500 Hz chain
GOALS = {'wake_p99_vs_cyclictest': 1.5, 'wbc_miss_fraction': 1e-5, 'end_to_end_us_p99': 1000.0}


def fail_usage(message):
    print('locomanip bench rt: ' + message, file=sys.stderr)
    sys.exit(2)


def rt_permitted():
    """Whether this user may use SCHED_FIFO and mlockall (what the processes will try)."""
    fifo = subprocess.run(['chrt', '-f', '1', 'true'], capture_output=True).returncode == 0
    try:
        import resource
        soft, _ = resource.getrlimit(resource.RLIMIT_MEMLOCK)
        memlock = os.geteuid() == 0 or soft == resource.RLIM_INFINITY
    except (ImportError, OSError):
        memlock = False
    return {'sched_fifo': fifo, 'mlockall': memlock}


STRESSORS = {'cpu': lambda args: ['--cpu', str(args.cpus)],
             'vm': lambda args: ['--vm', '1', '--vm-bytes', '256M'],
             'hdd': lambda args: ['--hdd', '1', '--hdd-bytes', '64M']}


def parse_stressors(text):
    """'cpu,vm,hdd' -> ['cpu', 'vm', 'hdd'] in that order; usage error on an unknown or empty list."""
    names = [n.strip() for n in text.split(',') if n.strip()]
    unknown = [n for n in names if n not in STRESSORS]
    if not names or unknown:
        fail_usage('--stressors %r: expected a comma-separated subset of %s' % (text, ','.join(STRESSORS)))
    return [n for n in STRESSORS if n in names]


def start_stress(args, out):
    """The chosen stressors at normal priority for the whole run (None with --no-stress)."""
    if args.no_stress:
        return None, []
    tmp = os.path.join(out, 'stress-tmp')
    os.makedirs(tmp, exist_ok=True)
    cmd = ['stress-ng']
    for name in args.stressors:
        cmd += STRESSORS[name](args)
    cmd += ['--temp-path', tmp, '--timeout', '%ds' % int(args.duration + 60), '--metrics-brief']
    log = open(os.path.join(out, 'stress-ng.log'), 'w')
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True), cmd


def start_cyclictest(args, out, permitted):
    """One thread per CPU at the controller's priority, 1 ms interval, for the run's duration."""
    threads = os.cpu_count() or 1
    cmd = ['cyclictest', '-q', '-i', '1000', '-t', str(threads), '-a', '0-%d' % (threads - 1), '-D',
           '%ds' % int(args.duration + 20), '-h', '20000', '--histfile=' + os.path.join(out, 'cyclictest.hist'),
           '--json=' + os.path.join(out, 'cyclictest.json')]
    if permitted['mlockall']:
        cmd.append('-m')
    if permitted['sched_fifo']:
        cmd += ['-p', str(CYCLICTEST_PRIORITY)]
    log = open(os.path.join(out, 'cyclictest.log'), 'w')
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True), cmd


def stop(proc):
    if proc is None or proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGINT)  # cyclictest writes its histogram and JSON on SIGINT
        proc.wait(timeout=20)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


def run_stack(args, out, timing_dir, use_rt):
    cmd = [LOCOMANIP, 'run', '--clock', 'wall', '--world', 'realistic', '--duration', str(args.duration),
           '--scenario', args.scenario, '--stack', 'benchrt', '--out', os.path.join(out, 'run'),
           '--var', 'teleop=' + args.teleop, '--var', 'dds_domain=%d' % args.dds_domain]
    if use_rt:
        cmd += ['--preset', RT_PRESET]
    for var in args.var:
        cmd += ['--var', var]
    env = dict(os.environ, LOCOMANIP_TIMING_DIR=timing_dir)
    log = open(os.path.join(out, 'run.log'), 'w')
    started = time.monotonic()
    proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    tty = sys.stdout.isatty()
    last_line = 0.0
    while proc.poll() is None:
        time.sleep(1.0)
        elapsed = time.monotonic() - started
        total = args.duration + 25  # start-up and shutdown take about 25 s
        if args.json or (not tty and elapsed - last_line < 30):
            continue
        last_line = elapsed
        line = '  %4.0f s of about %.0f s, ETA %.0f s' % (elapsed, total, max(0.0, total - elapsed))
        print('\r' + line if tty else line, end='' if tty else '\n', flush=True)
    if tty and not args.json:
        print()
    return proc.returncode, cmd


def cyclictest_result(out):
    """Overall p99/max from cyclictest's histogram file (per-thread columns of 1 µs bins)."""
    path = os.path.join(out, 'cyclictest.hist')
    counts = {}
    maxima = []
    if not os.path.exists(path):
        return None
    for line in open(path):
        if line.startswith('#'):
            m = re.match(r'# Max Latencies:\s+(.*)', line)
            if m:
                maxima = [int(v) for v in m.group(1).split()]
            continue
        fields = line.split()
        if len(fields) >= 2 and fields[0].isdigit():
            counts[int(fields[0])] = counts.get(int(fields[0]), 0) + sum(int(v) for v in fields[1:])
    n = sum(counts.values())
    if n == 0:
        return None

    def quantile(q):
        seen = 0
        for us in sorted(counts):
            seen += counts[us]
            if seen >= q * n:
                return us + 1  # the bin's upper edge, as the stack's histograms report
        return max(counts)
    mx = max(maxima) if maxima else max(counts)
    return {'samples': n, 'p50_us': quantile(0.5), 'p99_us': quantile(0.99), 'p999_us': quantile(0.999),
            'max_us': mx, 'bins': sorted(counts.items())}


def load_timing(timing_dir):
    reports = {}
    for name in sorted(os.listdir(timing_dir)) if os.path.isdir(timing_dir) else []:
        if name.endswith('.json'):
            with open(os.path.join(timing_dir, name)) as f:
                r = json.load(f)
            reports[r['process']] = r
    return reports


def summarise(args, out, timing, cyclic, run_summary, permitted, use_rt, stress_cmd, run_rc):
    processes = {}
    for name, r in timing.items():
        if r['cycles'] == 0:  # the simulator (the robot's stand-in) runs a loop of its own, not PeriodicLoop
            continue
        processes[name] = {'cycles': r['cycles'], 'misses': r['misses'], 'skipped': r['skipped'],
                           'timeouts': r.get('timeouts', 0),
                           'period_us': r['period_us'],
                           'p50_wake_us': r['wake_late_us']['p50'], 'p99_wake_us': r['wake_late_us']['p99'],
                           'p999_wake_us': r['wake_late_us']['p999'], 'max_wake_us': r['wake_late_us']['max'],
                           'p50_cycle_us': r['cycle_us']['p50'], 'p99_cycle_us': r['cycle_us']['p99'],
                           'p999_cycle_us': r['cycle_us']['p999'], 'max_cycle_us': r['cycle_us']['max'],
                           'misses_per_second': r['misses_per_second']}
    driver = timing.get('go2-driver', {}).get('extras', {})
    e2e = driver.get('end_to_end_us', {})
    direct = driver.get('state_to_command_us', {})
    age = driver.get('lowstate_age_at_take_us', {})
    plan_age = timing.get('controller', {}).get('extras', {}).get('plan_age_at_use_us', {})
    fell = bool(run_summary.get('fell')) if run_summary else None
    result = {
        'duration_s': args.duration, 'stress': stress_cmd, 'rt_requested': use_rt, 'rt_permitted': permitted,
        'variables': args.var,
        'run_exit_code': run_rc, 'fell': fell,
        'distance_m': run_summary.get('distance_m') if run_summary else None,
        'final_mode': run_summary.get('final_mode') if run_summary else None,
        'faulted': run_summary.get('faulted') if run_summary else None,
        'fault_reason': run_summary.get('fault_reason') if run_summary else None,
        'processes': processes,
        'end_to_end_us_p50': e2e.get('p50'), 'end_to_end_us_p99': e2e.get('p99'),
        'end_to_end_us_p999': e2e.get('p999'), 'end_to_end_us_max': e2e.get('max'),
        'end_to_end_samples': e2e.get('count'),
        'state_to_command_us_p99': direct.get('p99'), 'lowstate_age_at_take_us_p99': age.get('p99'),
        'plan_age_at_use_us_p50': plan_age.get('p50'), 'plan_age_at_use_us_p99': plan_age.get('p99'),
        'plan_age_at_use_us_max': plan_age.get('max'),
        'cyclictest_p99_us': cyclic['p99_us'] if cyclic else None,
        'cyclictest_max_us': cyclic['max_us'] if cyclic else None,
        'cyclictest_samples': cyclic['samples'] if cyclic else None,
    }
    result['goals'] = goals(result)
    return result


def goals(r):
    g = {}
    ref = r['cyclictest_p99_us']
    for p in REALTIME_PROCESSES:
        s = r['processes'].get(p)
        if s and ref:
            bound = GOALS['wake_p99_vs_cyclictest'] * ref
            g['wake_p99_%s' % p] = {'value_us': s['p99_wake_us'], 'bound_us': bound, 'met': s['p99_wake_us'] <= bound}
    wbc = r['processes'].get('controller')
    if wbc:
        fraction = wbc['misses'] / max(1, wbc['cycles'])
        g['wbc_misses'] = {'value': fraction, 'bound': GOALS['wbc_miss_fraction'],
                           'met': fraction <= GOALS['wbc_miss_fraction']}
    if r['end_to_end_us_p99'] is not None:
        g['end_to_end_p99'] = {'value_us': r['end_to_end_us_p99'], 'bound_us': GOALS['end_to_end_us_p99'],
                               'met': r['end_to_end_us_p99'] <= GOALS['end_to_end_us_p99']}
    g['no_fall'] = {'met': r['fell'] is False}
    return g


def write_markdown(r, out):
    lines = ['# locomanip bench rt: %.0f s on the wall clock, %s' %
             (r['duration_s'], 'under stress-ng load' if r['stress'] else 'no load'), '',
             'Real-time settings: requested %s; SCHED_FIFO %s, mlockall %s. Fell: %s, distance %.1f m, final mode %s.' %
             (r['rt_requested'], 'permitted' if r['rt_permitted']['sched_fifo'] else 'NOT permitted',
              'permitted' if r['rt_permitted']['mlockall'] else 'NOT permitted', r['fell'],
              r['distance_m'] or 0.0, r['final_mode']), '',
             'Wake-up: after the due time on the grid; for the stages that follow their input (go2-driver, '
             'estimator, controller: daemon/runtime/arrival_loop.hpp) after the input\'s arrival, and "no input" '
             'counts their cycles that ran without it (it was later than the grace).', '',
             '| process | cycles | misses | no input | wake p50 / p99 / p99.9 / max (µs) | cycle p50 / p99 / max (µs) |',
             '|---|---|---|---|---|---|']
    for name, s in sorted(r['processes'].items()):
        lines.append('| %s | %d | %d | %d | %.0f / %.0f / %.0f / %.0f | %.0f / %.0f / %.0f |' % (
            name, s['cycles'], s['misses'], s['timeouts'], s['p50_wake_us'], s['p99_wake_us'], s['p999_wake_us'], s['max_wake_us'],
            s['p50_cycle_us'], s['p99_cycle_us'], s['max_cycle_us']))
    fmt = lambda v: '–' if v is None else '%.0f' % v
    lines += ['', 'cyclictest (same CPUs, SCHED_FIFO %d): p99 %s µs, max %s µs.' % (
        CYCLICTEST_PRIORITY, fmt(r['cyclictest_p99_us']), fmt(r['cyclictest_max_us'])),
        'End to end, LowState → LowCmd through the estimator: p50 %s, p99 %s, p99.9 %s, max %s µs (%s states); '
        'the LowState\'s age when the driver took it p99 %s µs; plan age at use p50 %s, p99 %s µs.' % (
            fmt(r['end_to_end_us_p50']), fmt(r['end_to_end_us_p99']), fmt(r['end_to_end_us_p999']),
            fmt(r['end_to_end_us_max']), r['end_to_end_samples'], fmt(r['lowstate_age_at_take_us_p99']),
            fmt(r['plan_age_at_use_us_p50']), fmt(r['plan_age_at_use_us_p99'])), '', '| goal | value | met |',
        '|---|---|---|']
    for name, g in r['goals'].items():
        value = g.get('value_us', g.get('value', ''))
        bound = g.get('bound_us', g.get('bound', ''))
        lines.append('| %s | %s%s | %s |' % (name, value, ' (bound %s)' % bound if bound != '' else '',
                                            'yes' if g['met'] else '**no**'))
    with open(os.path.join(out, 'rt.md'), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    return '\n'.join(lines)


def plot(r, timing, cyclic, out):
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    ax = axes[0]
    for name in REALTIME_PROCESSES:
        rep = timing.get(name)
        if rep:
            bins = rep['wake_late_us']['bins']
            ax.step([b[0] for b in bins], [b[1] for b in bins], where='post', label=name)
    if cyclic:
        ax.step([b[0] for b in cyclic['bins']], [b[1] for b in cyclic['bins']], where='post', color='k',
                label='cyclictest')
    ax.set_xscale('symlog', linthresh=100)
    ax.set_yscale('log')
    ax.set_xlabel('wake-up lateness (µs)')
    ax.set_ylabel('cycles')
    ax.set_title('wake-up latency')
    ax.legend(fontsize=8)
    ax = axes[1]
    extras = timing.get('go2-driver', {}).get('extras', {})
    for key, label in [('end_to_end_us', 'LowState → LowCmd (via estimator)'),
                       ('state_to_command_us', 'go2.state → LowCmd (direct)'),
                       ('lowstate_age_at_take_us', 'LowState age at take')]:
        if key in extras:
            width = 50.0  # µs: the 1 µs bins rebinned, so the shape shows rather than the noise
            merged = {}
            for lower, count in extras[key]['bins']:
                merged[width * int(lower // width)] = merged.get(width * int(lower // width), 0) + count
            xs = sorted(merged)
            ax.step(xs, [merged[x] for x in xs], where='post',
                    label='%s (p99 %.0f µs)' % (label, extras[key]['p99']))
    ax.axvline(GOALS['end_to_end_us_p99'], color='r', ls='--', lw=0.8, label='goal p99 1 ms')
    ax.set_yscale('log')
    ax.set_xlabel('latency (µs)')
    ax.set_title('end to end')
    ax.legend(fontsize=8)
    ax = axes[2]
    for name in REALTIME_PROCESSES + ['nmpc', 'sim']:
        s = r['processes'].get(name)
        if s and s['misses_per_second']:
            ax.plot(range(len(s['misses_per_second'])), s['misses_per_second'], label=name, lw=0.8)
    ax.set_xlabel('run time (s)')
    ax.set_ylabel('missed cycles per second')
    ax.set_title('misses over time')
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(out, 'rt.png')
    fig.savefig(path, dpi=110)
    return path


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--duration', type=float, default=600.0, help='seconds of wall-clock trotting (default 600)')
    ap.add_argument('--quick', action='store_true', help='30 s (CI)')
    ap.add_argument('--out', default='out/rt')
    ap.add_argument('--json', action='store_true', help='print the JSON instead of the table')
    ap.add_argument('--dds-domain', type=int, default=214, help='the stack\'s DDS domain')
    ap.add_argument('--cpus', type=int, default=os.cpu_count() or 1, help='stress-ng CPU stressors')
    ap.add_argument('--no-stress', action='store_true', help='no stress-ng (the idle reference)')
    ap.add_argument('--no-rt', action='store_true', help='the stack without its real-time settings')
    ap.add_argument('--stressors', default='cpu,vm,hdd',
                    help='stress-ng classes, a subset of cpu,vm,hdd (default all): which load causes which misses')
    ap.add_argument('--scenario', default=None, help='scenario YAML (default config/scenarios/flat.yaml)')
    ap.add_argument('--teleop', default=None, help='teleop script (default config/teleop/trot_circle.yaml)')
    ap.add_argument('--var', action='append', default=[], metavar='NAME=VALUE',
                    help='a deployment variable of the run (config/sim.yaml), e.g. kinova_grid_offset_us=500; '
                         'repeatable')
    args = ap.parse_args()
    args.stressors = parse_stressors(args.stressors)
    if args.quick:
        args.duration = 30.0
    if args.duration < 10:
        fail_usage('--duration must be at least 10 s (stand-up and the trot start take about 5 s)')
    # The build tree's source checkout, the working directory's, or the installed one (as `locomanip run`).
    config_dir = next((d for d in [os.path.join(BIN, '..', '..', 'config'), 'config', '/etc/locomanip']
                       if os.path.exists(os.path.join(d, 'teleop', 'trot_circle.yaml'))), 'config')
    args.scenario = args.scenario or os.path.join(config_dir, 'scenarios', 'flat.yaml')
    args.teleop = args.teleop or os.path.join(config_dir, 'teleop', 'trot_circle.yaml')
    for tool, package in [('stress-ng', 'stress-ng'), ('cyclictest', 'rt-tests'), ('chrt', 'util-linux')]:
        if shutil.which(tool) is None and not (tool == 'stress-ng' and args.no_stress):
            fail_usage('%s not found: apt-get install %s' % (tool, package))
    out = os.path.abspath(args.out)
    timing_dir = os.path.join(out, 'timing')
    shutil.rmtree(timing_dir, ignore_errors=True)
    os.makedirs(timing_dir)
    permitted = rt_permitted()
    use_rt = not args.no_rt
    if use_rt and not permitted['sched_fifo'] and not args.json:
        print('locomanip bench rt: SCHED_FIFO is not permitted here: the stack runs without it (see rt.json)')
    cyclictest, _ = start_cyclictest(args, out, permitted)
    stress, stress_cmd = start_stress(args, out)
    try:
        time.sleep(2.0)  # the load is on before the stack starts
        run_rc, _ = run_stack(args, out, timing_dir, use_rt and permitted['sched_fifo'])
    finally:
        stop(stress)
        stop(cyclictest)
    run_summary = None
    summary_path = os.path.join(out, 'run', 'summary.json')
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            run_summary = json.load(f)
    timing = load_timing(timing_dir)
    cyclic = cyclictest_result(out)
    r = summarise(args, out, timing, cyclic, run_summary, permitted, use_rt, stress_cmd, run_rc)
    r['plot'] = plot(r, timing, cyclic, out)
    with open(os.path.join(out, 'rt.json'), 'w') as f:
        json.dump(r, f, indent=1)
    text = write_markdown(r, out)
    print(json.dumps(r, indent=1) if args.json else text)
    if not args.json:
        print('\nrt.json, rt.md%s in %s' % (', rt.png' if r['plot'] else '', out))
    return 0 if run_summary is not None and timing else 1


if __name__ == '__main__':
    sys.exit(main())

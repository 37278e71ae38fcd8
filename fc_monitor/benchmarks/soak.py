"""
Soak benchmark of the live node: 10 minutes at a crane's rate, reported per minute.

Three processes on loopback DDS, as in :mod:`fc_monitor.benchmarks.node`: this one
publishes ``crane/joint_states`` at 200 Hz (the slew turning slowly, 2 deg/s, so that
one joint state in fifty moves it beyond the 0.5 deg deadband and is a recompute; with
``rate_hz`` and ``jitter_deg``, a faster stream whose slew jitters, so that every joint
state crosses the deadband) and a wave spectrum every 5 s (a sea that is calm, moderate
or a swell on the load's pendulum, so that the alert is OK, WARN or ERROR part of the
time and the advisor runs); the node under test logs as on board; a receiver process
records when each ``natural_frequencies`` and ``resonance_alert`` arrives, and the
node's own counts of recomputes and of advice on limits worked out (``fc_monitor:
advice``) from ``/diagnostics``. Per window (a minute; 5 s with ``quick``): latency p50
and p99 (joint state published -> frequencies received, matched by value as
:mod:`fc_monitor.benchmarks.node` does), the node's resident memory and CPU share (from
``/proc``; the advice process is not in it), the outputs, decisions (the node's own
count, per second) and advice, the longest an input waited for its decision on the
node's decisions thread (its ``decision_lag_max_s``), and the time from each new sea
published to the first alert about it received (matched by its Hs, the alert's
``hs_m``): the goal of issue 20 is at most :data:`GOAL_SEA_TO_ALERT_S` in every window,
at any joint-state rate and jitter. With jitter the frequencies are not matched to the
joint state that caused them (every slew is another one): no p50/p99. The pass criteria
are about trends (no growth of memory or latency) and the decisions keeping up
(:data:`DECISION_LAG_LIMIT_S`), not about speed; the goal of issue 11 (p99 below
:data:`GOAL_P99_MS` in every window while the advice runs) is reported beside them.
"""

import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional

from fc_monitor.benchmarks.node import _proc_stats, caller_domain, wait_until_heard
from fc_monitor.ros.harness import loopback_env, NodeProcess, Peer
import numpy as np

RATE_HZ = 200.0
#: slew per joint state: 2 deg/s at 200 Hz, a recompute every 50 messages (0.5 deg deadband)
STEP_DEG = 0.01
SLEW_RANGE_DEG = 170.0
WIRE_M = 12.837
SPECTRUM_PERIOD_S = 5.0
#: the sea, one spectrum every 5 s, round and round: (Hs m, Tp s). The swell's peak is on
#: the slow pendulum of the load at the benchmark's wire length (ERROR), the moderate sea
#: is beside it (WARN). The order makes every minute (two rounds) and the first and last
#: thirds of the quick run (two spectra each) the same sea, so that their figures compare
PENDULUM = 0.2322                  # rad/s, the default model's slow pendulum at slew 180
CALM, MODERATE, SWELL = ((0.1, 6.0), (1.0, 2 * math.pi / PENDULUM * 0.8),
                         (2.0, 2 * math.pi / PENDULUM))
SEA = (CALM, SWELL, MODERATE, SWELL, CALM, SWELL)
#: memory may grow this much from the first window after warm-up to the last
MEMORY_TOLERANCE = (0.10, 5.0)                # (fraction, MiB)
#: p99 may grow this much from the first third of the windows to the last
P99_FACTOR, P99_CEILING_MS = 2.0, 20.0
#: the goal (issue 11): joint state to frequencies p99 below this in every window, ms
GOAL_P99_MS = 20.0
#: the decisions (their own thread) may trail an input by at most this, s: the longest
#: wait of an input for its decision between two of the node's ticks (decision_lag_max_s)
DECISION_LAG_LIMIT_S = 1.0
#: the goal (issue 20): a new sea in the alert within this, s, in every window
GOAL_SEA_TO_ALERT_S = 1.0

RECEIVER = """
import sys, time, rclpy
from rclpy.node import Node
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64MultiArray
from fc_monitor.benchmarks.node import say_when_heard, spin_until_sent
from fc_monitor.ros.outputs import LATCHED
rclpy.init()
n = Node('soak_receiver')
out = []
heard = n.create_subscription(Float64MultiArray, '/fc_monitor/natural_frequencies',
                              lambda m: out.append(f'F {time.time()!r} {m.data[0]!r}'),
                              LATCHED)
def level(m):
    return m.level[0] if isinstance(m.level, bytes) else int(m.level)
def alert(m):
    hs = next((v.value for v in m.values if v.key == 'hs_m'), 'nan') or 'nan'
    out.append(f'A {time.time()!r} {level(m)} {hs}')
n.create_subscription(DiagnosticStatus, '/fc_monitor/resonance_alert', alert, LATCHED)
# the node's counts: status -> [(key, line tag)]
WATCHED = {'fc_monitor: model': [('recomputes', 'D'), ('decisions', 'C')],
           'fc_monitor: inputs': [('decision_lag_max_s', 'L')],
           'fc_monitor: advice': [('computed', 'V')]}
def diagnostics(m):
    for s in m.status:
        for key, tag in WATCHED.get(s.name, ()):
            for v in s.values:
                if v.key == key:
                    out.append(f'{tag} {time.time()!r} {v.value}')
n.create_subscription(DiagnosticArray, '/diagnostics', diagnostics, QoSProfile(depth=50))
def last_frequencies():
    return next((float(line.split()[1]) for line in reversed(out) if line[0] == 'F'), 0.0)
say_when_heard(n, heard)
spin_until_sent(n, last_frequencies, float(sys.argv[1]))
sys.stdout.write('\\n'.join(out))
"""

LEVELS = {0: 'OK', 1: 'WARN', 2: 'ERROR', 3: 'STALE'}


def _keys(slews_deg: np.ndarray) -> Dict[float, int]:
    """Map the first natural frequency of an output to the slew that caused it."""
    from fc_monitor.model import geometry, load_model, solve_batch
    model = load_model()
    batch = solve_batch(model, geometry(model, slews_deg, np.full(slews_deg.shape, WIRE_M)))
    return {w: i for i, w in enumerate(batch.omega_rad_s[:, 0].tolist())}


def _spectrum_message(hs_m: float, tp_s: float):
    from fc_monitor.assessment import jonswap
    from fc_monitor.ros.messages import spectrum_message
    s = jonswap(hs_m, tp_s, 3.3)
    return spectrum_message(s.omega_rad_s, s.s_m2s_rad)


def _match(sent: List[tuple], received: List[tuple]) -> List[tuple]:
    """Return (publish time, latency) of each output matched to its joint state."""
    matched = []
    j = 0
    for t_recv, i in received:
        if i is None:
            continue
        k = j
        while k < len(sent) and sent[k][1] != i:
            k += 1
        if k < len(sent):
            matched.append((sent[k][0], t_recv - sent[k][0]))
            j = k + 1
    return matched


def run(quick: bool = False, domain_id: int = None,
        wave_heading_deg: Optional[float] = None, rate_hz: float = RATE_HZ,
        jitter_deg: float = 0.0) -> dict:
    """
    Soak the node: 10 minutes (``quick``: 30 s); return the figures per window.

    Parameters
    ----------
    quick : bool
        30 s in windows of 5 s instead of 10 minutes in windows of a minute.
    domain_id : int or None
        DDS domain of the three processes (None: one picked from the process id).
    wave_heading_deg : float or None
        The node's ``wave_heading_deg`` parameter (a crane that knows where the waves
        come from); None: none, so that every new sea is scanned for the worst heading.
    rate_hz : float
        Joint states per second (200, a crane's; 2000 or 5000, a flood).
    jitter_deg : float
        Each joint state's slew off the slow ramp by up to this, uniformly (0.6: every
        one crosses the 0.5 deg deadband).

    """
    duration_s, window_s = (30.0, 5.0) if quick else (600.0, 60.0)
    if domain_id is None:
        domain_id = caller_domain(10 + os.getpid() % 40)
    slews_deg = np.arange(0.0, SLEW_RANGE_DEG, STEP_DEG)
    seas = [_spectrum_message(hs, tp) for hs, tp in SEA]
    from sensor_msgs.msg import JointState

    n_windows = int(round(duration_s / window_s))
    samples = []                                  # (time, cpu s, rss MiB) at window edges
    sent: List[tuple] = []                        # (time published, slew index)
    spectra_sent: List[float] = []
    with tempfile.TemporaryDirectory() as tmp:
        params = {'log_dir': tmp}
        if wave_heading_deg is not None:
            params['wave_heading_deg'] = float(wave_heading_deg)
        server = NodeProcess(domain_id, None, params, Path(tmp) / 'out',
                             ros_args=['--log-level', 'warn'])
        receiver = subprocess.Popen([sys.executable, '-c', RECEIVER, str(duration_s + 10.0)],
                                    env=loopback_env(domain_id), stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, text=True)
        peer = Peer(domain_id, '', name='soak_crane', subscribe=False)
        try:
            joints, spectra = peer.joints, peer.spectra
            deadline = time.time() + 20.0
            while joints.get_subscription_count() < 1 or spectra.get_subscription_count() < 1:
                if time.time() > deadline:
                    raise RuntimeError('the node did not subscribe')
                time.sleep(0.05)
            wait_until_heard(receiver)        # the receiver has discovered the node too
            start = time.time()
            samples.append((start, *_proc_stats(server.pid)))
            n = int(duration_s * rate_hz)
            rng = np.random.default_rng(20)
            next_spectrum, sea, window = start, 0, 1
            for k in range(n):
                wait = start + k / rate_hz - time.time()
                if wait > 0.0002:
                    time.sleep(wait)
                t = time.time()
                if t >= start + window * window_s:
                    samples.append((t, *_proc_stats(server.pid)))
                    window += 1
                if t >= next_spectrum:
                    spectra.publish(seas[sea % len(seas)])
                    spectra_sent.append((t, SEA[sea % len(SEA)][0]))
                    sea += 1
                    next_spectrum += SPECTRUM_PERIOD_S
                # the slew ramps at 2 deg/s whatever the rate (and jitters about it)
                i = int(k * RATE_HZ / rate_hz) % len(slews_deg)
                slew = slews_deg[i] + (rng.uniform(-jitter_deg, jitter_deg) if jitter_deg
                                       else 0.0)
                t = time.time()
                joints.publish(JointState(name=['slew', 'hoist'],
                                          position=[math.radians(slew), WIRE_M]))
                sent.append((t, None if jitter_deg else i))
            t = time.time()
            samples.append((t, *_proc_stats(server.pid)))
            time.sleep(1.0)
        finally:
            peer.close()
        out, _ = receiver.communicate(timeout=duration_s + 40.0)
        server.stop(timeout_s=20.0)
    keys = _keys(slews_deg) if not jitter_deg else {}
    frequencies, alerts, recomputes, advice, lags, decisions = [], [], [], [], [], []
    for line in out.splitlines():
        parts = line.split()
        if parts and parts[0] == 'A' and len(parts) == 4:
            alerts.append((float(parts[1]), int(parts[2]), float(parts[3])))
            continue
        if len(parts) != 3:
            continue
        if parts[0] == 'F':
            frequencies.append((float(parts[1]), keys.get(float(parts[2]))))
        elif parts[0] == 'D':
            recomputes.append((float(parts[1]), int(parts[2])))
        elif parts[0] == 'V':
            advice.append((float(parts[1]), int(parts[2])))
        elif parts[0] == 'L':
            lags.append((float(parts[1]), float(parts[2])))
        elif parts[0] == 'C':
            decisions.append((float(parts[1]), int(parts[2])))
    matched = _match(sent, frequencies)
    figures = _report(quick, window_s, n_windows, start, samples, sent, spectra_sent,
                      frequencies, matched, alerts, recomputes, advice, lags, decisions,
                      rate_hz=rate_hz, jitter_deg=jitter_deg)
    return {**figures, 'wave_heading_deg': wave_heading_deg}


def sea_to_alert(spectra_sent: List[tuple], alerts: List[tuple]) -> List[tuple]:
    """
    Return (publish time, s to the first alert about it) of each new sea published.

    A new sea: an Hs other than the one before; the alert about it: the first received
    after it whose ``hs_m`` is that Hs (to 1 %, the sea's own rounding); NaN if none came.
    """
    out, before = [], None
    for t, hs in spectra_sent:
        if hs != before:
            came = next((ta for ta, _, h in alerts
                         if ta >= t and abs(h - hs) <= 0.01 * hs), math.nan)
            out.append((t, came - t))
        before = hs
    return out


def _count(times, t0: float, t1: float) -> int:
    return sum(1 for t in times if t0 <= t < t1)


def _counted(counts, t0: float, t1: float) -> Optional[int]:
    """Return how much a counter (time, value) of /diagnostics rose from t0 to t1."""
    before = [c for t, c in counts if t < t0]
    upto = [c for t, c in counts if t < t1]
    return (upto[-1] - before[-1]) if before and upto else None


def _report(quick, window_s, n_windows, start, samples, sent, spectra_sent, frequencies,
            matched, alerts, recomputes, advice=(), lags=(), decisions=(),
            rate_hz=RATE_HZ, jitter_deg=0.0) -> dict:
    windows = []
    news = sea_to_alert(spectra_sent, alerts)
    for w in range(n_windows):
        t0, t1 = start + w * window_s, start + (w + 1) * window_s
        lat = np.array([d for t, d in matched if t0 <= t < t1])
        edge0, edge1 = samples[min(w, len(samples) - 1)], samples[min(w + 1, len(samples) - 1)]
        windows.append({
            'window': w, 'start_s': w * window_s, 'joint_states': _count(
                (t for t, _ in sent), t0, t1),
            'spectra': _count((t for t, _ in spectra_sent), t0, t1),
            'frequencies': _count((t for t, _ in frequencies), t0, t1),
            'matched': int(lat.size),
            'alerts': _count((t for t, _, _ in alerts), t0, t1),
            'alert_levels': sorted({LEVELS.get(v, str(v)) for t, v, _ in alerts
                                    if t0 <= t < t1}),
            # a new sea published in the window, to the first alert about it, ms
            'sea_to_alert_ms': max((d * 1e3 for t, d in news if t0 <= t < t1),
                                   default=float('nan')),
            # the node's own count of decisions (a configuration, a sea, a heading)
            'decisions_per_s': ((_counted(decisions, t0, t1) or 0) / window_s
                                if decisions else float('nan')),
            # decisions: an assessment on each recompute and on each spectrum
            'recomputes': _counted(recomputes, t0, t1),
            # advice on limits worked out (in the node's advice process) in the window
            'advice': _counted(advice, t0, t1),
            # the longest an input waited for its decision (the node's decisions thread)
            'decision_lag_ms': max((lag * 1e3 for t, lag in lags if t0 <= t < t1),
                                   default=float('nan')),
            'p50_ms': float(np.percentile(lat, 50) * 1e3) if lat.size else float('nan'),
            'p99_ms': float(np.percentile(lat, 99) * 1e3) if lat.size else float('nan'),
            'rss_mib': edge1[2],
            'cpu_share': (edge1[1] - edge0[1]) / max(edge1[0] - edge0[0], 1e-9),
        })
    end = start + n_windows * window_s
    in_run = [v for t, v, _ in alerts if start <= t < end]
    for w in windows:
        w['decisions'] = (w['recomputes'] or 0) + w['spectra']
    return {'quick': quick, 'window_s': window_s, 'rate_hz': rate_hz, 'step_deg': STEP_DEG,
            'jitter_deg': jitter_deg, 'spectrum_period_s': SPECTRUM_PERIOD_S,
            'windows': windows,
            'totals': {'joint_states': len(sent), 'spectra': len(spectra_sent),
                       'frequencies': len(frequencies), 'matched': len(matched),
                       'alerts': sum(w['alerts'] for w in windows),
                       'alert_levels': {LEVELS.get(v, str(v)): in_run.count(v)
                                        for v in sorted(set(in_run))}},
            **_verdict(windows)}


def _verdict(windows: List[dict]) -> dict:
    """Apply the pass criteria: no upward trend in memory or in p99 latency."""
    reasons, ok = [], True
    if len(windows) < 3:
        return {'pass': False, 'reasons': ['fewer than three windows']}
    first, last = windows[1], windows[-1]          # the first window is the warm-up
    fraction, mib = MEMORY_TOLERANCE
    limit = first['rss_mib'] * (1 + fraction) + mib
    good = last['rss_mib'] <= limit
    ok &= good
    reasons.append(f'memory: last window {last["rss_mib"]:.1f} MiB, first after warm-up '
                   f'{first["rss_mib"]:.1f} MiB, limit {limit:.1f} MiB: '
                   + ('no growth' if good else 'GROWS'))
    third = max(len(windows) // 3, 1)
    p99 = [w['p99_ms'] for w in windows]
    head = float(np.nanmedian(p99[:third])) if any(x == x for x in p99[:third]) else math.nan
    tail = float(np.nanmedian(p99[-third:])) if any(x == x for x in p99[-third:]) else math.nan
    matching = any(w['matched'] > 0 for w in windows)      # none with jitter: not matched
    if matching:
        good = tail == tail and (tail <= P99_FACTOR * head or tail < P99_CEILING_MS)
        ok &= good
        reasons.append(f'p99 latency: median of the last third {tail:.2f} ms, of the first '
                       f'third {head:.2f} ms (limit {P99_FACTOR:g} x, or under '
                       f'{P99_CEILING_MS:g} ms): ' + ('no growth' if good else 'GROWS'))
    else:
        # a jittering slew is another configuration in every joint state: an output cannot
        # be matched to the one behind it by its value, so there is no latency to trend
        # (the decisions' own wait and the new sea's time to the alert stand for it below)
        reasons.append('p99 latency: not measured (a jittering slew: outputs are not matched '
                       'to their joint states)')
    if matching and not all(w['matched'] > 0 for w in windows):
        ok = False
        reasons.append('a window without any matched output')
    lags = [w.get('decision_lag_ms', math.nan) for w in windows]
    if any(lag == lag for lag in lags):
        slow = [w['window'] for w, lag in zip(windows, lags)
                if not lag <= DECISION_LAG_LIMIT_S * 1e3]
        ok &= not slow
        reasons.append(f'decisions: the longest wait of an input for its decision '
                       f'{np.nanmax(lags):.0f} ms (limit {DECISION_LAG_LIMIT_S * 1e3:.0f} ms in '
                       f'every window): ' + (f'over in {len(slow)} of {len(windows)}' if slow
                                             else 'they keep up'))
    over = [w['window'] for w in windows if not w['p99_ms'] < GOAL_P99_MS] if matching else []
    if matching:
        reasons.append(f'goal: p99 below {GOAL_P99_MS:g} ms in every window: '
                       + (f'missed in {len(over)} of {len(windows)} (worst '
                          f'{max(p99):.1f} ms)' if over else
                          f'met (worst {max(p99):.1f} ms)'))
    seas = [w.get('sea_to_alert_ms', math.nan) for w in windows]
    timed = [x for x in seas if x == x]
    late = [w['window'] for w, x in zip(windows, seas)
            if x == x and not x <= GOAL_SEA_TO_ALERT_S * 1e3]
    if any(w['spectra'] for w in windows):
        missing = [w['window'] for w, x in zip(windows, seas) if w['spectra'] and x != x]
        reasons.append(f'goal: a new sea in the alert within {GOAL_SEA_TO_ALERT_S:g} s in '
                       f'every window: '
                       + ('no alert came for a new sea in ' + str(len(missing)) + ' window(s)'
                          if missing else
                          (f'missed in {len(late)} of {len(windows)} (worst '
                           f'{max(timed):.0f} ms)' if late else
                           f'met (worst {max(timed):.0f} ms)')))
        over = over + late + missing
    return {'pass': bool(ok), 'reasons': reasons,
            'p99_first_third_ms': head, 'p99_last_third_ms': tail,
            'goal_p99_ms': GOAL_P99_MS, 'goal_sea_to_alert_s': GOAL_SEA_TO_ALERT_S,
            'goal_met': not over, 'windows_over_goal': sorted(set(over))}


def format_report(r: dict) -> str:
    """Format the soak figures for people."""
    unit = 's' if r['quick'] else 'min'
    scale = 1.0 if r['quick'] else 60.0
    tot = r['totals']
    jitter = r.get('jitter_deg') or 0.0
    lines = [f'soak of the live node: JointState at {r["rate_hz"]:g} Hz (slew '
             f'{r["step_deg"] * RATE_HZ:g} deg/s'
             + (f', jittering +-{jitter:g} deg' if jitter else '')
             + f'), a wave spectrum every '
             f'{r["spectrum_period_s"]:g} s, windows of {r["window_s"]:g} s; '
             + ('no wave heading (the worst heading of each new sea)'
                if r.get('wave_heading_deg') is None else
                f'wave_heading_deg {r["wave_heading_deg"]:g}'),
             f'  {"window":>7} {"p50 ms":>7} {"p99 ms":>7} {"rss MiB":>8} {"cpu %":>6} '
             f'{"joints":>7} {"freqs":>6} {"alerts":>6} {"dec/s":>6} {"advice":>6} '
             f'{"lag ms":>6} {"sea ms":>6}  levels']
    for w in r['windows']:
        advice = '' if w.get('advice') is None else str(w['advice'])
        lag = w.get('decision_lag_ms', math.nan)
        lag = '' if lag != lag else f'{lag:.0f}'
        sea = w.get('sea_to_alert_ms', math.nan)
        sea = '' if sea != sea else f'{sea:.0f}'
        rate = w.get('decisions_per_s', math.nan)
        rate = '' if rate != rate else f'{rate:.1f}'
        lines.append(f'  {w["start_s"] / scale:>5g}{unit:<2} {w["p50_ms"]:7.2f} '
                     f'{w["p99_ms"]:7.2f} {w["rss_mib"]:8.1f} {w["cpu_share"] * 100:6.0f} '
                     f'{w["joint_states"]:7d} {w["frequencies"]:6d} {w["alerts"]:6d} '
                     f'{rate:>6} {advice:>6} {lag:>6} {sea:>6}  '
                     f'{",".join(w["alert_levels"])}')
    lines.append(f'  total: {tot["joint_states"]} joint states, {tot["spectra"]} spectra, '
                 f'{tot["frequencies"]} frequencies ({tot["matched"]} matched), '
                 f'{tot["alerts"]} alerts {tot["alert_levels"]}')
    lines += ['  ' + reason for reason in r['reasons']]
    lines.append(f'  pass: {r["pass"]}')
    return '\n'.join(lines)


if __name__ == '__main__':
    print(format_report(run(quick='--quick' in sys.argv)))
    sys.exit(0)

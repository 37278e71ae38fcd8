"""
Replay benchmarks: throughput against ``mcap_ros2.reader`` alone, and memory vs. length.

A simulated bag (JointState at 50 Hz, a spectrum every 10 s, a 5 s wind sea no mode
answers) is replayed with the decision log written, and read with
``mcap_ros2.reader.read_ros2_messages`` (every message decoded) in the same run; the
ratio of the two times is the figure (goal >= 0.5).  Resident memory is the peak RSS
of a child process replaying a bag of one length and of ten times that length
(goal: within 10 %, the replay streams).
"""

import json
import os
from pathlib import Path
import platform
import subprocess
import sys
import tempfile
import time
from typing import Any, Dict

from fc_monitor.scenario import Scenario, SeaState

_CHILD = """
import resource, sys, time
from fc_monitor.model import load_model
from fc_monitor.replay import replay
t = time.perf_counter()
s = replay(sys.argv[1], load_model(), out=sys.argv[2])
seconds = time.perf_counter() - t
# VmHWM: this process's own peak (ru_maxrss keeps the parent's peak across fork + exec)
try:
    with open('/proc/self/status') as f:
        kib = next(int(line.split()[1]) for line in f if line.startswith('VmHWM:'))
except (OSError, StopIteration):
    kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(s.message_count, seconds, kib)
"""


def bench_scenario(duration_s: float) -> Scenario:
    """Return the benchmark's crane: slowly slewing, 50 Hz joint states, a quiet sea."""
    return Scenario(name=f'bench {duration_s:g} s', duration_s=duration_s,
                    slew_deg=[(0.0, 90.0), (duration_s, 90.0 + duration_s / 60.0)],
                    wire_length_m=[(0.0, 12.837), (duration_s, 12.837)],
                    seas=[SeaState(0.0, 1.5, 5.0)], joint_state_rate_hz=50.0,
                    spectrum_period_s=10.0, slew_noise_deg=0.02, wire_noise_m=0.002, seed=7)


def _child(bag: Path, out: Path) -> Dict[str, float]:
    done = subprocess.run([sys.executable, '-c', _CHILD, str(bag), str(out)],
                          capture_output=True, text=True, check=True)
    count, seconds, rss_kib = done.stdout.split()
    return {'messages': int(count), 'replay_s': float(seconds),
            'peak_rss_mib': int(rss_kib) / 1024.0}


def run(quick: bool = False) -> Dict[str, Any]:
    """Run the replay benchmarks; ``quick``: 6-minute and 1-hour bags instead of 1 h, 10 h."""
    from fc_monitor.model import load_model
    from fc_monitor.replay import replay, write_scenario_bag
    from mcap_ros2.reader import read_ros2_messages

    short_s, long_s = (360.0, 3600.0) if quick else (3600.0, 36000.0)
    with tempfile.TemporaryDirectory(prefix='fc_monitor_bench_') as tmp:
        folder = Path(tmp)
        bag = folder / 'short.mcap'
        t = time.perf_counter()
        written = write_scenario_bag(bench_scenario(short_s), bag)
        simulate_s = time.perf_counter() - t
        model = load_model()
        t = time.perf_counter()
        read = sum(1 for _ in read_ros2_messages(str(bag)))
        reader_s = time.perf_counter() - t
        t = time.perf_counter()
        summary = replay(bag, model, out=folder / 'out.mcap')
        replay_s = time.perf_counter() - t
        long_bag = folder / 'long.mcap'
        write_scenario_bag(bench_scenario(long_s), long_bag)
        memory = {'short': _child(bag, folder / 'o1.mcap'),
                  'long': _child(long_bag, folder / 'o2.mcap')}
        figures = {
            'machine': {'machine': platform.machine(), 'cpus': os.cpu_count(),
                        'python': platform.python_version()},
            'quick': quick,
            'throughput': {
                'bag_s': short_s, 'messages': read, 'bag_bytes': written.file_bytes,
                'simulate_s': simulate_s, 'mcap_ros2_reader_s': reader_s,
                'replay_s': replay_s, 'replay_messages_per_s': summary.message_count / replay_s,
                'ratio_to_reader': reader_s / replay_s, 'goal_ratio': 0.5,
                'decisions': summary.decisions},
            'memory': {'short_bag_s': short_s, 'long_bag_s': long_s, **memory,
                       'ratio_long_to_short': memory['long']['peak_rss_mib']
                       / memory['short']['peak_rss_mib'], 'goal_ratio': 1.1},
        }
    return figures


def format_report(f: Dict[str, Any]) -> str:
    """Format the replay figures for people."""
    th, mem = f['throughput'], f['memory']
    verdict = {True: 'meets', False: 'misses'}
    return '\n'.join([
        f'replay of a simulated {th["bag_s"]:g} s bag ({th["messages"]} messages, '
        f'{th["bag_bytes"] / 1e6:.1f} MB)' + (' (quick run)' if f['quick'] else ''),
        f'  mcap_ros2.reader alone:  {th["mcap_ros2_reader_s"]:7.2f} s',
        f'  fc-monitor replay:       {th["replay_s"]:7.2f} s '
        f'({th["replay_messages_per_s"]:.0f} messages/s, decision log written)',
        f'  ratio {th["ratio_to_reader"]:.2f} (goal >= {th["goal_ratio"]:g}: '
        f'{verdict[th["ratio_to_reader"] >= th["goal_ratio"]]} it)',
        f'peak resident memory: {mem["short"]["peak_rss_mib"]:.0f} MiB for {mem["short_bag_s"]:g}'
        f' s, {mem["long"]["peak_rss_mib"]:.0f} MiB for {mem["long_bag_s"]:g} s: ratio '
        f'{mem["ratio_long_to_short"]:.2f} (goal <= {mem["goal_ratio"]:g}: '
        f'{verdict[mem["ratio_long_to_short"] <= mem["goal_ratio"]]} it)',
    ])


if __name__ == '__main__':
    print(json.dumps(run(quick='--quick' in sys.argv), indent=2))

"""Decisions on the newest state: bounded work at any input rate, deterministic in input time."""

import math
import random

from fc_monitor.assessment import jonswap, Level
from fc_monitor.monitor.core import Monitor, with_thresholds
from fc_monitor.monitor.schedule import CONFIGURATION, DecisionSchedule, SEA
from fc_monitor.monitor.settings import MonitorSettings
import pytest

CALM = jonswap(0.3, 6.0, 3.3)
DANGER = jonswap(1.3, 26.0, 3.3)           # a long swell on the pendulum: ERROR


def spectrum_fields(sea):
    n = len(sea.omega_rad_s)
    return ([('omega_rad_s;S_m2s_rad', 2, 2 * n), ('bin', n, n)],
            list(sea.omega_rad_s) + list(sea.s_m2s_rad))


def test_a_change_is_decided_at_once_then_at_most_once_a_period_on_the_newest():
    s = DecisionSchedule(0.1, 0.5)
    assert s.want(CONFIGURATION, 0.0)               # the first: at once
    s.decided(0.0, CONFIGURATION)
    assert not s.want(CONFIGURATION, 0.03) and s.due_s == pytest.approx(0.1, abs=1e-12)
    assert not s.want(CONFIGURATION, 0.06) and s.due_s == pytest.approx(0.1, abs=1e-12)
    assert not s.is_due(0.0999) and s.is_due(0.1)
    s.decided(0.1)
    assert s.due_s is None and not s.waiting
    assert s.want(CONFIGURATION, 0.2 + 0.1 - 0.1)   # 0.2: a period after 0.1, at once
    s.decided(0.2, CONFIGURATION)
    # a new sea is decided at once while a configuration waits, and takes it with it
    assert not s.want(CONFIGURATION, 0.25)
    assert s.want(SEA, 0.26)
    s.decided(0.26, SEA)
    assert not s.waiting and s.last == {CONFIGURATION: 0.26, SEA: 0.26}
    assert not s.want(SEA, 0.5) and s.due_s == pytest.approx(0.76, abs=1e-12)


def _flood(monitor, rate_hz, seconds, jitter_deg, sea_at_s, flushes=()):
    """Feed joint states at ``rate_hz`` jittering about slew 90 and a sea; return updates."""
    rng = random.Random(1)
    updates = []
    flush_at = sorted(flushes)
    monitor.on_spectrum(0.0, *spectrum_fields(CALM))
    n = int(rate_hz * seconds)
    for i in range(n):
        t = i / rate_hz
        while flush_at and flush_at[0] <= t:     # a live node's timer: any extra flushes
            u = monitor.flush(flush_at.pop(0))
            if u is not None:
                updates.append(u)
        u = monitor.flush(t)
        if u is not None:
            updates.append(u)
        slew = 90.0 + rng.uniform(-jitter_deg, jitter_deg)
        updates.append(monitor.on_joint_state(t, ['slew'], [math.radians(slew)]))
        if sea_at_s is not None and i == int(sea_at_s * rate_hz):
            updates.append(monitor.on_spectrum(t, *spectrum_fields(DANGER)))
        if i % int(rate_hz) == 0:
            updates.append(monitor.tick(t))
    return updates


def test_a_5_khz_jittering_stream_makes_at_most_ten_decisions_a_second(paper_model):
    monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=5.0))
    updates = _flood(monitor, 5000.0, 4.0, 0.6, sea_at_s=2.0)
    recomputes = [u.time_s for u in updates if u.modes is not None]
    # messages jitter across the 0.5 deg deadband (a recompute each, decided one by one),
    # yet at most one recompute a decision period (0.1 s) and one for the new sea
    assert 5 <= len(recomputes) <= 4.0 / 0.1 + 2, len(recomputes)
    assert all(b - a >= 0.1 - 1e-9 or b == a for a, b in zip(recomputes, recomputes[1:]))
    assert monitor.decisions <= 4.0 / 0.1 + 2 + 2
    assert monitor.ledger.stats['joint_states'].received == 20000     # every one counted
    # the new sea at 2 s is in the alert at once: it never waits behind joint states
    error = next(u for u in updates if u.alert is not None and u.alert.level == Level.ERROR)
    assert error.time_s == pytest.approx(2.0, abs=1e-9)


def test_extra_flushes_at_any_time_never_change_what_is_decided_or_when(paper_model):
    def run(flushes):
        monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=5.0))
        return [(u.time_s, None if u.modes is None else u.modes.slew_deg,
                 None if u.alert is None else (u.alert.level, u.alert.message))
                for u in _flood(monitor, 500.0, 3.0, 0.6, sea_at_s=1.5, flushes=flushes)
                if u.modes is not None or u.alert is not None]
    plain = run(())
    rng = random.Random(7)
    # the live node's timer flushes whenever it runs: the decisions are the replay's
    assert run([rng.uniform(0.0, 3.0) for _ in range(300)]) == plain
    assert len(plain) > 5 and any(modes is not None for _, modes, _ in plain)


def test_a_flood_of_new_spectra_is_decided_at_most_every_sea_period(paper_model):
    monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=5.0))
    monitor.on_joint_state(0.0, ['slew'], [math.radians(90.0)])
    decided = []
    for i in range(400 * 3):                    # 400 Hz, each a sea of its own
        t = i / 400.0
        for u in (monitor.flush(t),
                  monitor.on_spectrum(t, *spectrum_fields(jonswap(0.5 + 1e-4 * i, 8.0, 3.3)))):
            if u is not None and u.decision is not None:
                decided.append(u.time_s)
    assert 3 <= len(decided) <= 3.0 / 0.5 + 1, decided
    # the sea decided last is the newest received before its due time (bin for bin)
    newest = jonswap(0.5 + 1e-4 * (round(decided[-1] * 400.0) - 1), 8.0, 3.3)
    assert list(monitor.spectrum.s_m2s_rad) == list(newest.s_m2s_rad)


def test_a_reading_that_jitters_back_within_the_deadband_is_not_recomputed(paper_model):
    monitor = Monitor(paper_model)
    monitor.on_joint_state(0.0, ['slew'], [math.radians(90.0)])
    assert monitor.recomputes == 1
    monitor.on_joint_state(0.05, ['slew'], [math.radians(91.0)])        # waits for 0.1 s
    monitor.on_joint_state(0.07, ['slew'], [math.radians(90.2)])        # back: newest
    assert monitor.flush(0.1).modes is None and monitor.recomputes == 1


def test_a_held_level_falls_at_its_off_delay_whatever_the_ticks(paper_model):
    """
    The end of an off-delay is due like a decision: the level falls at that time exactly.

    The live node's ticks and replay's are at other times (a timer against a grid of log
    time); the level must not fall at whichever of them comes first after the hold.
    """
    from fc_monitor.monitor.core import flush_all

    def run(tick_phase_s):
        monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=1.0))
        updates = []
        next_tick = tick_phase_s
        for i in range(int(50.0 * 6.0)):         # joint states at 50 Hz within the deadband
            t = i / 50.0
            while next_tick <= t:                 # the node's 1 s timer, at its own phase
                updates += flush_all(monitor, next_tick) + [monitor.tick(next_tick)]
                next_tick += 1.0
            updates += flush_all(monitor, t)
            updates.append(monitor.on_joint_state(t, ['slew'], [math.radians(90.0)]))
            if i == 0:
                updates.append(monitor.on_spectrum(t, *spectrum_fields(DANGER)))
            if i == 50:                            # the swell is gone at 1 s
                updates.append(monitor.on_spectrum(t, *spectrum_fields(CALM)))
        return [(u.time_s, u.alert.level) for u in updates if u.alert is not None]

    plain = run(0.0)
    assert plain[0][1] == Level.ERROR, plain
    falls = [t for (t, level), (_, before) in zip(plain[1:], plain) if level < before]
    # the calm sea at 1 s starts the hold; it ends 1 s later, at 2 s: not at a tick
    assert falls and falls[0] == pytest.approx(2.0, abs=1e-9), plain
    for phase in (0.013, 0.39, 0.7071):
        assert run(phase) == plain, phase

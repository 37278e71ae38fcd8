"""
Hostile input to the monitor's parsers and its pure core (hypothesis).

Allowed outcomes only: a message is accepted and everything computed from it is
finite and sane, or it is refused with :class:`InputError` (the parsers) or an
``Update`` with ``rejected`` set (the monitor), with a one-line reason. Never another
exception, and no memory growth however many messages are refused.
"""

import math
import tracemalloc

from fc_monitor.assessment import jonswap, Level
from fc_monitor.assessment.spectrum import (LAYOUT_HZ, LAYOUT_OMEGA, MAX_BINS, MAX_HS_M,
                                            MIN_HS_M, summarize, WaveSpectrum)
from fc_monitor.errors import InputError
from fc_monitor.monitor.core import Monitor, with_thresholds
from fc_monitor.monitor.inputs import read_joint_state, read_spectrum
from fc_monitor.monitor.settings import MonitorSettings
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

FUZZ = settings(deadline=None, database=None, max_examples=300,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
FEW = settings(deadline=None, database=None, max_examples=60,
               suppress_health_check=[HealthCheck.too_slow])

#: every kind of double: NaN, +-inf, huge, tiny, subnormal, signed zero
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True, allow_subnormal=True)
#: mostly plausible positions, sometimes anything
POSITION = st.one_of(st.floats(-10.0, 120.0), ANY_FLOAT,
                     st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e300, 1e308, -1e308]))
JOINT_NAME = st.one_of(st.sampled_from(['slew', 'hoist', 'luff', '', 'Slew', 'slew ']),
                       st.text(max_size=12))
LABEL = st.one_of(st.sampled_from([LAYOUT_OMEGA, LAYOUT_HZ, 'bin', '', 'omega_rad_s']),
                  st.text(max_size=20))
SIZE = st.one_of(st.integers(0, 8), st.integers(-2**31, 2**32), st.just(MAX_BINS),
                 st.just(MAX_BINS + 1))


@st.composite
def joint_messages(draw):
    """Return (names, positions) of a JointState, from well formed to garbage."""
    names = draw(st.lists(JOINT_NAME, max_size=6))
    if draw(st.booleans()):
        positions = [draw(POSITION) for _ in names]        # lengths agree
    else:
        positions = draw(st.lists(POSITION, max_size=6))
    return names, positions


@st.composite
def spectrum_messages(draw):
    """Return (dims, data) of a wave_spectrum message, from well formed to garbage."""
    kind = draw(st.sampled_from(['valid', 'mutated', 'garbage']))
    if kind == 'garbage':
        dims = draw(st.lists(st.tuples(LABEL, SIZE, SIZE), max_size=3))
        data = draw(st.lists(ANY_FLOAT, max_size=40))
        return dims, data
    n = draw(st.integers(1, 40))
    low = draw(st.floats(1e-3, 5.0))
    steps = draw(st.lists(st.floats(1e-6, 2.0), min_size=n - 1, max_size=n - 1))
    omega = list(np.cumsum([low] + steps))
    scale = draw(st.sampled_from([1.0, 1e-3, 1e-12, 1e-200, 1e3, 1e300]))
    density = [scale * draw(st.floats(0.0, 10.0)) for _ in range(n)]
    label = draw(st.sampled_from([LAYOUT_OMEGA, LAYOUT_HZ]))
    dims = [(label, 2, 2 * n), ('bin', n, n)]
    data = omega + density
    if kind == 'mutated':
        what = draw(st.sampled_from(['value', 'drop', 'extra', 'dims', 'swap']))
        if what == 'value':
            data[draw(st.integers(0, len(data) - 1))] = draw(ANY_FLOAT)
        elif what == 'drop':
            data.pop(draw(st.integers(0, len(data) - 1)))
        elif what == 'extra':
            data.append(draw(ANY_FLOAT))
        elif what == 'dims':
            i = draw(st.integers(0, 1))
            dims[i] = (draw(LABEL), draw(SIZE), draw(SIZE))
        else:
            data = density + omega
    return dims, data


def _one_line(reason: str) -> None:
    assert reason and '\n' not in reason, repr(reason)


def _check_spectrum(spectrum: WaveSpectrum) -> None:
    assert np.isfinite(spectrum.omega_rad_s).all() and (spectrum.omega_rad_s > 0).all()
    assert (np.diff(spectrum.omega_rad_s) > 0).all()
    assert np.isfinite(spectrum.s_m2s_rad).all() and (spectrum.s_m2s_rad >= 0).all()
    summary = summarize(spectrum)
    numbers = (summary.m0, summary.m1, summary.m2, summary.hs_m, summary.tp_s, summary.tz_s,
               summary.spectral_width)
    assert all(math.isfinite(x) for x in numbers)
    assert MIN_HS_M <= summary.hs_m <= MAX_HS_M


@FUZZ
@given(joint_messages(), st.sampled_from(['hoist', '']))
def test_read_joint_state_accepts_finite_configurations_or_raises_input_error(message,
                                                                              hoist):
    names, positions = message
    try:
        reading = read_joint_state(names, positions, 'slew', hoist)
    except InputError as err:
        _one_line(str(err))
        return
    assert math.isfinite(reading.slew_deg)
    assert reading.wire_length_m is None or (math.isfinite(reading.wire_length_m)
                                             and reading.wire_length_m > 0.0)


@FUZZ
@given(spectrum_messages())
def test_read_spectrum_accepts_sane_spectra_or_raises_input_error(message):
    dims, data = message
    try:
        spectrum = read_spectrum(dims, data)
    except InputError as err:
        _one_line(str(err))
        return
    _check_spectrum(spectrum)


SWELL = jonswap(2.0, 2 * math.pi / 0.3418, 3.3, np.linspace(0.05, 4.0, 64))


def _swell_message():
    n = len(SWELL.omega_rad_s)
    return ([(LAYOUT_OMEGA, 2, 2 * n), ('bin', n, n)],
            list(SWELL.omega_rad_s) + list(SWELL.s_m2s_rad))


TIME = st.one_of(st.floats(-1e3, 1e6), ANY_FLOAT)
ACTION = st.one_of(
    st.tuples(st.just('joint'), TIME, joint_messages()),
    st.tuples(st.just('good joint'), TIME, st.floats(-720.0, 720.0), st.floats(0.5, 60.0)),
    st.tuples(st.just('spectrum'), TIME, spectrum_messages()),
    st.tuples(st.just('good spectrum'), TIME),
    st.tuples(st.just('tick'), TIME))


def _apply(monitor, action):
    kind, time_s = action[0], action[1]
    if kind == 'joint':
        return monitor.on_joint_state(time_s, *action[2])
    if kind == 'good joint':
        return monitor.on_joint_state(time_s, ['slew', 'hoist'],
                                      [math.radians(action[2]), action[3]])
    if kind == 'spectrum':
        return monitor.on_spectrum(time_s, *action[2])
    if kind == 'good spectrum':
        return monitor.on_spectrum(time_s, *_swell_message())
    return monitor.tick(time_s)


def _check_update(monitor, update, time_s):
    if update.rejected is not None:
        _one_line(update.rejected)
        assert update.modes is None and update.decision is None and update.alert is None
    if update.modes is not None:
        omega = [m.omega_rad_s for m in update.modes.modes]
        assert omega and all(math.isfinite(w) and w > 0 for w in omega)
        assert omega == sorted(omega)
    if update.decision is not None:
        assert update.decision.level in tuple(Level)
        _one_line(update.decision.message)
    if update.alert is not None:
        _one_line(update.alert.message)
    for status in monitor.statuses(time_s):
        assert status.level in tuple(Level)
        _one_line(status.message)


def _sequence_test(monitor, actions):
    last_good = monitor.modes
    for action in actions:
        # as every adapter does: a decision that waited is made first, at its due time
        due = monitor.flush(action[1])
        if due is not None:
            assert due.rejected is None
            _check_update(monitor, due, due.time_s)
            last_good = monitor.modes
        update = _apply(monitor, action)
        _check_update(monitor, update, action[1])
        if update.rejected is not None:
            assert monitor.modes is last_good          # a refused message changes nothing
        last_good = monitor.modes


@pytest.mark.slow
@FUZZ
@given(st.lists(ACTION, max_size=12))
def test_monitor_sequences_accept_or_reject_and_never_raise(paper_model, actions):
    monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=5.0))
    _sequence_test(monitor, actions)


@pytest.mark.slow
@FEW
@given(st.lists(ACTION, max_size=6))
def test_monitor_sequences_with_advice_never_raise(paper_model, actions):
    from fc_monitor.assessment.resonance_advice import advise_sentence
    monitor = Monitor(paper_model, with_thresholds(MonitorSettings(), off_delay_s=5.0),
                      advise_sentence)
    monitor.on_joint_state(0.0, ['slew'], [math.pi])
    monitor.on_spectrum(0.0, *_swell_message())            # ERROR: advice is asked for
    _sequence_test(monitor, actions)


def _bad_joint(i):
    return ['slew', f'joint{i}'], [float('nan'), 1.0]   # the same reason every time


def _distinct_bad_spectrum(i):
    return [(f'label {i}', 2, 6), ('bin', 3, 3)], [1.0, 2.0, 3.0, 1.0, 1.0, 1.0]


@pytest.mark.slow
@pytest.mark.timeout(120)
def test_many_rejections_keep_memory_and_the_log_table_bounded(paper_model):
    monitor = Monitor(paper_model)
    t = 0.0

    def reject(start, count):
        nonlocal t
        for i in range(start, start + count):
            t += 0.001
            assert monitor.on_spectrum(t, *_distinct_bad_spectrum(i)).rejected
            assert monitor.on_joint_state(t, *_bad_joint(i)).rejected
            assert monitor.on_joint_state(t, [f'x{i}'], [0.0]).rejected

    reject(0, 2000)                                 # warm up: the table fills to its bound
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        reject(2000, 20000)
        grown = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    assert len(monitor.ledger.logged) <= 257
    assert grown < 200_000, f'{grown} bytes more after 60000 refused messages'
    inputs = dict(monitor.statuses(t)[1].values)
    assert inputs['wave_spectrum_rejected'] == '22000'
    assert inputs['joint_states_rejected'] == '44000'

"""
Advice that keeps up with the sea (issue 20): it stands for a similar sea and says so.

A wave radar gives a spectrum each second, each a little different; the advice on limits
takes 0.2-1.4 s in the node's niced process. Advice kept for the exact sea only was
obsolete before it came, and the live alert never said it. The tolerances are
``advice_cache``'s: Hs and Tp within 5 % of the advised sea's, the utilisation within 5 %.
"""

import math

from fc_monitor.assessment import jonswap, Level
from fc_monitor.monitor.advice_cache import (AdviceCache, AdviceCell, LimitAdviceKey,
                                             ResonanceAdviceKey, sea_clause, SEA_HS_RTOL,
                                             SEA_TP_RTOL, stands_for, UTILISATION_RTOL)
from fc_monitor.monitor.alert_gate import ALERT_MIN_INTERVAL_S
from fc_monitor.monitor.core import flush_all
import pytest

from .test_live_response import consistent, joints, monitor_of, spectrum_fields  # noqa: F401

ADVICE = 'slew 95-160 deg brings it within limits'
#: the advice on limits' measured cost in the node's process, s (docs/ros.md: 0.2-1.4 s,
#: the full product of configurations the longest)
ADVICE_COST_S = 1.4


def _key(sea=1, hs=2.2, tp=26.0, u=1.05, sector=0, wire=30, level=Level.ERROR):
    cell = AdviceCell(sector, wire, sea, hs, tp)
    return LimitAdviceKey(cell, 0.0, level, u)


def test_the_tolerances_are_the_stated_ones():
    assert (SEA_HS_RTOL, SEA_TP_RTOL, UTILISATION_RTOL) == (0.05, 0.05, 0.05)


def test_advice_stands_for_a_similar_sea_and_says_which():
    advised = _key()
    assert stands_for(advised, _key(sea=2, hs=2.3, tp=26.5, u=1.09))       # all within 5 %
    for other in (_key(sea=2, hs=2.35), _key(sea=2, tp=27.5), _key(sea=2, u=1.11),
                  _key(sea=2, level=Level.WARN), _key(sea=2, sector=1)):
        assert not stands_for(advised, other), other
    # the neighbouring sector or metre of wire only where the alert shows it meanwhile
    assert stands_for(advised, _key(sea=2, sector=1, wire=31), neighbours=True)
    assert not stands_for(advised, _key(sea=2, sector=2), neighbours=True)
    # the same sea (its count) stands whatever its figures: they are the same sea's
    assert stands_for(advised, _key(hs=math.nan, u=3.0))
    # a sea of unknown figures is not similar to any other
    assert not stands_for(_key(hs=math.nan), _key(sea=2, hs=math.nan))
    # resonance advice has no utilisation: the sea decides
    res = ResonanceAdviceKey(AdviceCell(0, 30, 1, 2.2, 26.0), None, Level.ERROR)
    assert stands_for(res, ResonanceAdviceKey(AdviceCell(0, 30, 2, 2.25, 26.0), None,
                                              Level.ERROR))
    assert not stands_for(res, advised) and not stands_for(advised, res)
    assert sea_clause(advised.cell, _key(sea=2).cell) == \
        'advice for the sea of Hs 2.20 m, Tp 26.0 s'
    assert sea_clause(advised.cell, _key(hs=2.3).cell) == ''      # the same sea


def test_asking_depends_on_what_was_asked_not_when_it_was_answered():
    at_once, never = AdviceCache(), AdviceCache()    # replay's, and a worker still busy
    seas = [_key(sea=i, hs=2.2 * (1 + 0.02 * math.sin(i - 1))) for i in range(1, 8)]
    seas += [_key(sea=8, hs=2.45), _key(sea=9, hs=2.44), _key(sea=10, hs=2.21)]
    asked = []
    for key in seas:
        asked.append(at_once.ask(key))
        assert never.ask(key) == asked[-1]
        if asked[-1]:
            at_once.take(key, ADVICE)
    # one ask for seven seas within 2 % of the first, one for the sea 11 % higher, one back
    assert asked == [True] + [False] * 6 + [True, False, True]
    # meanwhile the advice received stands for a similar sea, and says which it was for
    cache = AdviceCache()
    cache.ask(seas[0])
    cache.take(seas[0], ADVICE)
    assert cache.sentence_for(seas[0]) == ADVICE
    assert cache.sentence_for(seas[3]) == f'{ADVICE}; advice for the sea of Hs 2.20 m, ' \
        'Tp 26.0 s'
    assert cache.sentence_for(seas[7]) == ''                       # 11 % higher: not


def _run(model, answer_after_s, duration_s=14.0):
    """
    Feed a sustained ERROR with a new spectrum each second; answer each ask later.

    Return (the advice keys asked, in order, with their times; the alert messages by time).
    """
    monitor = monitor_of(model, wave_heading_deg=0.0)
    pending, asked, alerts = [], [], {}
    for k in range(int(duration_s * 10) + 1):
        t = round(0.1 * k, 9)
        updates = flush_all(monitor, t)                   # what is due first, as adapters do
        updates.append(monitor.on_joint_state(t, *joints(0.0, 30.0)))   # 10 Hz, still
        if k % 10 == 5:                                                # a spectrum a second
            hs = 1.0 * (1.0 + 0.02 * math.sin(k))                      # within 2 % of 1 m
            updates.append(monitor.on_spectrum(t, *spectrum_fields(jonswap(hs, 26.0, 3.3))))
        for due, key in list(pending):
            if due <= t + 1e-9:
                pending.remove((due, key))
                updates.append(monitor.apply_advice(t, key, ADVICE))
        request = monitor.advice_request()
        if request is not None:
            asked.append((t, request.key))
            pending.append((t + answer_after_s, request.key))
        for update in updates:
            if update.alert is not None:
                alerts[round(update.time_s, 9)] = update.alert
    return asked, alerts


def test_a_spectrum_each_second_keeps_the_advice_in_a_sustained_error(consistent):  # noqa: F811
    replayed, replay_alerts = _run(consistent, 0.0)
    live, live_alerts = _run(consistent, ADVICE_COST_S)
    # the same asks at the same log times (replay answers at once, the node later): one,
    # for the first ERROR's sea; the seas after it are within 2 % of it
    assert [(t, k) for t, k in live] == [(t, k) for t, k in replayed]
    assert len(live) == 1
    first_error = min(t for t, a in live_alerts.items() if a.level == Level.ERROR)
    assert live[0][0] == first_error
    # the advice is in the live alert from the ask + its cost + the alert's interval on
    # (an alert just published holds the next back that long), in every alert after
    # that, as in the replay's alerts at the same times
    bound = first_error + ADVICE_COST_S + ALERT_MIN_INTERVAL_S
    advised = [t for t, a in sorted(live_alerts.items()) if ADVICE in a.message]
    assert advised and advised[0] <= bound
    later = [t for t in live_alerts if t >= advised[0]]
    assert len(later) >= 10                               # a new sea each second: new alerts
    for t in later:
        assert live_alerts[t].level == Level.ERROR
        assert ADVICE in live_alerts[t].message, live_alerts[t].message
        in_replay = replay_alerts[max(u for u in replay_alerts if u <= t)]   # the last said
        assert live_alerts[t].message == in_replay.message
    # for another sea than the one it was worked out for, it says which
    said = [live_alerts[t].message for t in later]
    clause = f'; advice for the sea of Hs {live[0][1].cell.hs_m:.2f} m, Tp 26.0 s; '
    assert any(clause in m for m in said)
    assert all(m.index(ADVICE) < m.index('; allowable Hs') for m in said)


@pytest.mark.parametrize('hs', [1.1])
def test_a_sea_beyond_the_tolerance_asks_again(consistent, hs):  # noqa: F811
    monitor = monitor_of(consistent, wave_heading_deg=0.0)
    monitor.on_joint_state(0.0, *joints(0.0, 30.0))
    monitor.on_spectrum(0.5, *spectrum_fields(jonswap(1.0, 26.0, 3.3)))
    first = monitor.advice_request()
    monitor.apply_advice(0.6, first.key, ADVICE)
    monitor.on_spectrum(1.5, *spectrum_fields(jonswap(hs, 26.0, 3.3)))
    second = monitor.advice_request()
    assert second is not None and second.key.cell.sea != first.key.cell.sea
    # until its own advice comes, the alert has none: the last sea's does not stand
    assert ADVICE not in monitor.alert(1.5).message

"""The advice on limits agrees with full predictions and says what brings it within limits."""

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.model import Configuration
from fc_monitor.response import predict, ResponseSettings
from fc_monitor.response.limit_advice import advise_limits
from fc_monitor.response.predict import DEFAULT_LIMITS
import numpy as np
import pytest


#: The limits on what hangs from the crane only: the boom tip's accelerations are the
#: barge's and no wire length changes them, so the wire advice is tested without them.
LOAD_LIMITS = ResponseSettings(limits=tuple(lim for lim in DEFAULT_LIMITS
                                            if not lim.name.startswith('tip_')))


def _sea_at(model, cfg, heading, target, tp=9.0, settings=ResponseSettings()):
    """Return a JONSWAP sea in which the configuration's utilisation is about ``target``."""
    first = predict(model, cfg, jonswap(1.0, tp), heading, settings)
    return jonswap(first.allowable_hs_m * target, tp)


@pytest.mark.timeout(60)
def test_advice_agrees_with_predictions_and_names_what_clears(synthetic_model):
    # a swell on the load's pendulum, from ahead: the load tilt governs, and the pendulum
    # moves with the wire length
    cfg, heading, tp = Configuration(150.0), 0.0, 26.0
    sea = _sea_at(synthetic_model, cfg, heading, 1.1, tp, LOAD_LIMITS)
    pred = predict(synthetic_model, cfg, sea, heading, LOAD_LIMITS)
    assert pred.governing.startswith('load_tilt')
    advice = advise_limits(synthetic_model, pred, sea)
    assert advice.utilisation == pytest.approx(pred.max_utilisation, rel=0.02)
    assert advice.utilisation > 1.0 and advice.sentence.endswith('brings it within limits')
    # spot checks against full predictions (own grid, drag iterated per configuration)
    for slew in advice.sector_slew_deg[::18]:
        full = predict(synthetic_model, Configuration(slew), sea, heading, LOAD_LIMITS,
                       allowable=False)
        i = int(np.flatnonzero(advice.sector_slew_deg == slew)[0])
        assert advice.sector_utilisation[i] == pytest.approx(full.max_utilisation, rel=0.05)
    clear = np.flatnonzero(advice.wire_utilisation < 0.95)
    assert clear.size, 'the test sea should let some wire lengths clear'
    for i in clear[:: max(1, clear.size // 3)]:
        full = predict(synthetic_model, Configuration(150.0, advice.wire_lengths_m[i]), sea,
                       heading, LOAD_LIMITS, allowable=False)
        assert full.max_utilisation < 1.0
    assert 'wire' in advice.sentence
    # a single change brings it within limits: the product of every combination is not
    # worked out (issue 23: seconds more)
    assert advice.product is None and advice.combination is None


def test_most_of_the_circle_is_said_as_what_it_is_not():
    from fc_monitor.response.limit_advice import advice_sentence, LimitAdvice
    headings = np.arange(0.0, 360.0, 15.0)
    sectors = np.arange(0.0, 360.0, 5.0)

    def advice(heading_util, sector_util):
        return LimitAdvice(180.0, 20.0, 0.0, 1.5, sectors, sector_util, np.array([20.0]),
                           np.array([1.5]), headings, heading_util, '')

    only_head_seas = np.where(headings == 0.0, 1.5, 0.5)
    stern_sector = np.where(np.abs(sectors - 180.0) <= 10.0, 1.5, 0.5)
    assert advice_sentence(advice(only_head_seas, np.full(72, 1.5))) == (
        'waves from any heading but 0 deg brings it within limits')
    assert advice_sentence(advice(np.full(24, 1.5), stern_sector)) == (
        'any slew but 170-190 deg brings it within limits')
    # less than half, or two parts excluded: the parts that are within limits
    beam = np.where(np.isin(headings, (90.0, 270.0)), 0.5, 1.5)
    assert advice_sentence(advice(beam, np.full(72, 1.5))) == (
        'waves from 90 deg or 270 deg brings it within limits')
    two_out = np.where(np.isin(headings, (0.0, 180.0)), 1.5, 0.5)
    assert advice_sentence(advice(two_out, np.full(72, 1.5))) == (
        'waves from 15-165 deg or 195-345 deg brings it within limits')
    assert advice_sentence(advice(np.full(24, 0.5), np.full(72, 1.5))) == (
        'waves from any heading brings it within limits')


def test_advice_within_limits_says_nothing(synthetic_model):
    cfg, heading = Configuration(150.0), 30.0
    sea = _sea_at(synthetic_model, cfg, heading, 0.5)
    pred = predict(synthetic_model, cfg, sea, heading)
    advice = advise_limits(synthetic_model, pred, sea)
    assert advice.utilisation < 1.0 and advice.sentence == ''
    assert np.isnan(advice.wire_utilisation).any()      # the model refuses long wires


@pytest.mark.timeout(60)
def test_advice_with_modal_damping_on_the_capytaine_barge(consistent_model):
    """Along a wire line the number of rigid-body modes may change: still one answer each."""
    from fc_monitor.response import ResponseSettings
    cfg, heading, sea = Configuration(180.0), 90.0, jonswap(1.0, 10.0)
    plain = advise_limits(consistent_model, predict(consistent_model, cfg, sea, heading), sea)
    damped_settings = ResponseSettings(extra_zeta=0.05)
    damped = advise_limits(consistent_model,
                           predict(consistent_model, cfg, sea, heading, damped_settings), sea,
                           damped_settings)
    assert damped.utilisation < plain.utilisation
    ok = np.isfinite(plain.wire_utilisation)
    assert (damped.wire_utilisation[ok] <= plain.wire_utilisation[ok] * 1.001).all()

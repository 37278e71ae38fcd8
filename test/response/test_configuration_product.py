"""The full product of slew sectors, wire lengths and headings: direct solves, the combination."""

from dataclasses import replace

from fc_monitor.assessment.spectrum import jonswap
from fc_monitor.model import Configuration
from fc_monitor.response import (configuration_product, limit_advice, predict,
                                 ResponseSettings, system)
from fc_monitor.response.configuration_product import (
    advice_grid, ADVICE_POINTS, ConfigurationProduct, held_drag, nearest_combination,
    product_utilisation)
import numpy as np
import pytest

#: Utilisations of the product against the direct solves of the same configurations,
#: absolute: the product leaves out the frequencies whose S d omega is below 1e-6 of the
#: largest (1e-5 at most in the seas of docs/response.md) and sums in another order
#: (1e-13); the goal of issue 23 is 1e-3
TOLERANCE = 1e-3


def _direct(model, pred, sea, settings, slew, wires, heading):
    """Return the advice's direct solve of a line: its configurations on the whole grid."""
    omega = advice_grid(model, ADVICE_POINTS)
    depth, value = held_drag(pred)
    return limit_advice._utilisation(model, np.full(len(wires), float(slew)), wires, heading,
                                     omega, system.spectrum_weights(omega, sea), depth, value,
                                     settings, True)


@pytest.mark.slow
@pytest.mark.timeout(300)
@pytest.mark.parametrize('tp_s', [6.0, 10.0, 16.0])
def test_product_equals_direct_solves_on_a_sample(consistent_model, tp_s):
    settings = ResponseSettings()
    sea = jonswap(1.0, tp_s)
    pred = predict(consistent_model, Configuration(150.0), sea, 30.0, settings)
    rng = np.random.default_rng(int(tp_s))
    # every sector (the rational form of the maps, as the advice works it out), a sample
    # of them and of the headings solved directly
    product = product_utilisation(consistent_model, pred, sea, settings)
    assert len(product.slews_deg) >= configuration_product.RATIONAL_MIN_SLEWS[3]
    assert product.frequencies < ADVICE_POINTS          # the band is narrower than the grid
    for k in rng.choice(len(product.headings_deg), 3, replace=False):
        heading = float(product.headings_deg[k])
        for i in np.sort(rng.choice(len(product.slews_deg), 3, replace=False)):
            slew = float(product.slews_deg[i])
            direct = _direct(consistent_model, pred, sea, settings, slew,
                             product.wire_lengths_m, heading)
            got = product.utilisation[i, :, k]
            assert np.array_equal(np.isnan(direct), np.isnan(got)), (slew, heading)
            ok = np.isfinite(direct)
            assert ok.sum() > 10
            assert np.abs(got[ok] - direct[ok]).max() <= TOLERANCE, (slew, heading)


@pytest.mark.timeout(120)
def test_product_on_the_synthetic_model_with_modal_damping(synthetic_model):
    """The load in the water (held drag) and an extra modal damping: still the direct solve."""
    settings = ResponseSettings(extra_zeta=0.03)
    sea = jonswap(1.0, 9.0)
    pred = predict(synthetic_model, Configuration(150.0), sea, 0.0, settings)
    wires = np.arange(4.0, 40.0, 5.0)
    product = product_utilisation(synthetic_model, pred, sea, settings, slews_deg=[40.0, 150.0],
                                  wire_lengths_m=wires, headings_deg=[0.0, 75.0])
    for i, slew in enumerate((40.0, 150.0)):
        for k, heading in enumerate((0.0, 75.0)):
            direct = _direct(synthetic_model, pred, sea, settings, slew, wires, heading)
            got = product.utilisation[i, :, k]
            assert np.array_equal(np.isnan(direct), np.isnan(got))
            ok = np.isfinite(direct)
            assert ok.any() and np.abs(got[ok] - direct[ok]).max() <= TOLERANCE


@pytest.mark.timeout(120)
def test_the_woodbury_update_in_the_water_equals_the_direct_solves(synthetic_model):
    """The rank-3 update (consistent formulation, no modal damping), the load's drag held."""
    model = replace(synthetic_model, formulation='consistent')
    settings = ResponseSettings()
    sea = jonswap(1.0, 9.0)
    pred = predict(model, Configuration(150.0), sea, 0.0, settings)
    assert pred.immersion_m > 0.0                        # the held drag is in the system
    wires = np.arange(4.0, 40.0, 5.0)
    slews, heads = [40.0, 150.0, 275.0], [0.0, 75.0, 200.0]
    load = configuration_product._LoadParts(model, 40.0, wires, advice_grid(model, 50),
                                            held_drag(pred), settings)
    assert configuration_product._woodbury_parts(model, load, settings) is not None
    product = product_utilisation(model, pred, sea, settings, slews_deg=slews,
                                  wire_lengths_m=wires, headings_deg=heads)
    for i, slew in enumerate(slews):
        for k, heading in enumerate(heads):
            direct = _direct(model, pred, sea, settings, slew, wires, heading)
            got = product.utilisation[i, :, k]
            assert np.array_equal(np.isnan(direct), np.isnan(got))
            ok = np.isfinite(direct)
            assert ok.any() and np.abs(got[ok] - direct[ok]).max() <= TOLERANCE


def test_the_update_is_left_to_direct_solves_where_it_does_not_hold(synthetic_model):
    """
    The paper's tip-load moment turns in its yaw column: a rank-4 update; not so others.

    The symmetric formulation's turns in a row too (rank 5, not built); a modal damping
    is made of each configuration's own modes.
    """
    settings = ResponseSettings()
    sea = jonswap(1.0, 9.0)
    pred = predict(synthetic_model, Configuration(150.0), sea, 0.0, settings)
    load = configuration_product._LoadParts(synthetic_model, 40.0, np.array([10.0, 20.0]),
                                            advice_grid(synthetic_model, 20), held_drag(pred),
                                            settings)
    assert synthetic_model.formulation == 'paper'
    assert configuration_product._woodbury_parts(synthetic_model, load, settings)['rank'] == 4
    consistent = replace(synthetic_model, formulation='consistent')
    assert configuration_product._woodbury_parts(consistent, load, settings)['rank'] == 3
    assert configuration_product._woodbury_parts(
        consistent, load, replace(settings, extra_zeta=0.03)) is None
    assert configuration_product._woodbury_parts(
        synthetic_model, load, replace(settings, formulation='symmetric')) is None


@pytest.mark.timeout(120)
def test_the_paper_formulation_s_rank_4_update_equals_the_direct_solves(synthetic_model):
    """The paper's formulation, the load in the water: at each slew and in rational form."""
    settings = ResponseSettings()
    sea = jonswap(1.0, 9.0)
    pred = predict(synthetic_model, Configuration(150.0), sea, 0.0, settings)
    wires, heads = np.arange(4.0, 40.0, 5.0), [0.0, 75.0, 200.0]
    many = np.arange(0.0, 360.0, 360.0 / configuration_product.RATIONAL_MIN_SLEWS[4])
    for slews, sample in (([40.0, 150.0, 275.0], [0, 1, 2]), (many, [3, 17, 30])):
        product = product_utilisation(synthetic_model, pred, sea, settings, slews_deg=slews,
                                      wire_lengths_m=wires, headings_deg=heads,
                                      exact_margin=0.0)
        for i in sample:
            for k, heading in enumerate(heads):
                direct = _direct(synthetic_model, pred, sea, settings, slews[i], wires, heading)
                got = product.utilisation[i, :, k]
                assert np.array_equal(np.isnan(direct), np.isnan(got))
                ok = np.isfinite(direct)
                # single precision, the frequencies under the band left out: 1e-6 seen
                assert ok.any() and np.abs(got[ok] - direct[ok]).max() <= 1e-5 * direct[ok].max()


def _product(util):
    slews = np.arange(0.0, 360.0, 5.0)
    return ConfigurationProduct(slews, np.arange(1.0, util.shape[1] + 1.0),
                                np.arange(0.0, 360.0, 360.0 / util.shape[2]), util, 100)


def test_nearest_combination_against_a_brute_force_search():
    rng = np.random.default_rng(3)
    for _ in range(20):
        util = rng.uniform(0.9, 3.0, (72, 30, 4))
        util[rng.random(util.shape) < 0.1] = np.nan                       # refused
        slew, wire = float(rng.uniform(0.0, 360.0)), float(rng.uniform(1.0, 30.0))
        combo = nearest_combination(_product(util), slew, wire, 10.0)
        safe = np.where(np.isfinite(util), util, np.inf) < 1.0
        # the current heading is the product's nearest (0 deg); else the nearest with any
        order = [0, 1, 3, 2]
        h = next(k for k in order if safe[:, :, k].any())
        assert combo.heading_deg == 90.0 * h and combo.heading_changed == (h != 0)
        ds = np.abs((np.arange(0.0, 360.0, 5.0) - slew + 180.0) % 360.0 - 180.0) / 5.0
        dw = np.abs(np.arange(1.0, 31.0) - wire)
        best = np.where(safe[:, :, h], ds[:, None] + dw[None, :], np.inf).min()
        assert combo.steps == pytest.approx(best, abs=1e-12)
        # every configuration of the rectangle is within limits, the nearest inside it
        a, b = combo.slew_range_deg
        sectors = np.arange(0.0, 360.0, 5.0)
        inside = (sectors >= a) & (sectors <= b) if a <= b else (sectors >= a) | (sectors <= b)
        low, high = combo.wire_range_m
        lengths = (np.arange(1.0, 31.0) >= low) & (np.arange(1.0, 31.0) <= high)
        assert safe[np.ix_(inside, lengths, [h])].all()
        assert inside[int(combo.slew_deg / 5.0)] and low <= combo.wire_length_m <= high


def test_nearest_combination_through_north_and_none():
    util = np.full((72, 10, 24), 2.0)
    util[[70, 71, 0, 1], 4:7, 0] = 0.5                      # slew 350-5 deg, wire 5-7 m
    combo = nearest_combination(_product(util), 20.0, 1.0, 0.0)
    assert combo.slew_range_deg == (350.0, 5.0) and combo.wire_range_m == (5.0, 7.0)
    assert not combo.heading_changed
    assert limit_advice.combination_text(combo) == 'slew 350-5 deg with wire 5-7 m'
    assert nearest_combination(_product(np.full((72, 10, 24), 1.5)), 0.0, 1.0, 0.0) is None


def _advice(sector_u, wire_u, heading_u, product):
    combo = None if product is None else nearest_combination(product, 180.0, 20.0, 0.0)
    advice = limit_advice.LimitAdvice(
        180.0, 20.0, 0.0, 1.5, np.arange(0.0, 360.0, 5.0), sector_u, np.arange(1.0, 31.0),
        wire_u, np.arange(0.0, 360.0, 15.0), heading_u, '', product, combo)
    return limit_advice.advice_sentence(advice)


def test_the_sentence_names_a_combination_or_that_nothing_is_safe():
    over = (np.full(72, 1.5), np.full(30, 1.5), np.full(24, 1.5))
    util = np.full((72, 30, 24), 1.5)
    util[24:29, 15:20, 0] = 0.8                        # slew 120-140 deg with wire 16-20 m
    util[:, 25:, :] = np.nan                          # the model refuses 26-30 m
    assert _advice(*over, _product(util)) == (
        'slew 120-140 deg with wire 16-20 m brings it within limits (no slew, wire length '
        'or heading on its own does)')
    only_elsewhere = np.full((72, 30, 24), 1.5)
    only_elsewhere[24:29, 15:20, 3] = 0.8
    assert _advice(*over, _product(only_elsewhere)).startswith(
        'slew 120-140 deg with wire 16-20 m and waves from 45 deg brings it within limits')
    nothing = np.full((72, 30, 24), 1.5)
    nothing[:, 25:, :] = np.nan
    assert _advice(*over, _product(nothing)) == (
        'no slew, wire length (1-25 m) or heading, alone or together, brings it within limits')
    assert _advice(*over, None) == (
        'no slew, wire length or heading on its own brings it within limits')
    # a single change and a combination that needs both: both said, the single first
    wire_u = np.where(np.arange(1.0, 31.0) <= 3.0, 0.5, 1.5)
    shorter = np.full((72, 30, 24), 1.5)
    shorter[24:29, 9:14, 0] = 0.8
    assert _advice(over[0], wire_u, over[2], _product(shorter)) == (
        'wire <= 3 m or slew 120-140 deg with wire 10-14 m brings it within limits')
    # a combination at the current wire length is the slew line's: not said twice
    assert _advice(over[0], wire_u, over[2], _product(util)) == (
        'wire <= 3 m brings it within limits')


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_the_advice_works_the_product_out_where_no_single_change_helps(consistent_model):
    settings = ResponseSettings()
    sea = jonswap(1.0, 10.0)
    pred = predict(consistent_model, Configuration(150.0), sea, 30.0, settings)
    advice = limit_advice.advise_limits(consistent_model, pred, sea, settings)
    assert advice.utilisation > 1.0
    for line in (advice.sector_utilisation, advice.wire_utilisation,
                 advice.heading_utilisation):
        assert not (line < 1.0).any()
    product = advice.product
    assert product.utilisation.shape == (72, len(advice.wire_lengths_m), 24)
    assert product.headings_deg[0] == 30.0                  # from the current heading
    # the product's lines through the current configuration are the advice's lines where
    # they meet its grid: the heading line at the current slew's sector and wire
    i = int(np.flatnonzero(product.slews_deg == 150.0)[0])
    heads = product.headings_deg
    direct = _direct(consistent_model, pred, sea, settings, 150.0, product.wire_lengths_m,
                     float(heads[3]))
    ok = np.isfinite(direct)
    assert np.abs(product.utilisation[i, ok, 3] - direct[ok]).max() <= TOLERANCE
    combo = advice.combination
    if combo is None:
        assert not (np.nan_to_num(product.utilisation, nan=np.inf) < 1.0).any()
        assert advice.sentence.startswith('no slew, wire length (')
        assert advice.sentence.endswith(', alone or together, brings it within limits')
    else:
        assert advice.sentence.startswith(limit_advice.combination_text(combo))
        assert combo.utilisation < 1.0


@pytest.mark.timeout(120)
def test_the_rational_form_equals_the_update_at_each_slew(synthetic_model):
    """From RATIONAL_MIN_SLEWS slews on, the maps' rational form: the same utilisations."""
    model = replace(synthetic_model, formulation='consistent')
    settings = ResponseSettings()
    sea = jonswap(1.0, 9.0)
    pred = predict(model, Configuration(150.0), sea, 0.0, settings)
    slews = np.arange(0.0, 360.0, 360.0 / configuration_product.RATIONAL_MIN_SLEWS[3])
    grid = {'wire_lengths_m': np.arange(4.0, 40.0, 5.0), 'headings_deg': [0.0, 75.0, 200.0],
            'exact_margin': 0.0}
    rational = product_utilisation(model, pred, sea, settings, slews_deg=slews, **grid)
    half = len(slews) // 2
    each = np.concatenate([product_utilisation(model, pred, sea, settings, slews_deg=part,
                                               **grid).utilisation
                           for part in (slews[:half], slews[half:])])
    ok = np.isfinite(each)
    assert np.array_equal(ok, np.isfinite(rational.utilisation)) and ok.sum() > 200
    # both in single precision, each within 1e-5 relative of double (the test below)
    assert (np.abs(rational.utilisation[ok] - each[ok]) / each[ok]).max() <= 2e-5


@pytest.mark.timeout(120)
def test_cells_near_one_are_solved_again_in_double(synthetic_model):
    """
    The single-precision update within 1e-5 of double; within EXACT_MARGIN of 1: double.

    Which side of 1 a configuration is on must not depend on the computer's
    single-precision arithmetic (numpy's SIMD paths differ from one CPU to another):
    a configuration whose single-precision utilisation at any heading is within
    ``EXACT_MARGIN`` of 1 is solved again directly, in double.
    """
    model = replace(synthetic_model, formulation='consistent')
    settings = ResponseSettings()
    sea = jonswap(1.0, 9.0)
    pred = predict(model, Configuration(150.0), sea, 0.0, settings)
    grid = {'slews_deg': [40.0, 150.0, 275.0], 'wire_lengths_m': np.arange(4.0, 40.0, 5.0),
            'headings_deg': [0.0, 75.0, 200.0]}

    def product(limits_scale, margin):
        scaled = replace(settings, limits=tuple(replace(lim, value=lim.value * limits_scale)
                                                for lim in settings.limits))
        return product_utilisation(model, pred, sea, scaled, exact_margin=margin,
                                   **grid).utilisation

    single, double = product(1.0, 0.0), product(1.0, np.inf)
    ok = np.isfinite(double)
    assert np.array_equal(ok, np.isfinite(single)) and ok.sum() > 20
    # the bound the margin is ten times: single against double precision, relative
    assert (np.abs(single[ok] - double[ok]) / double[ok]).max() <= \
        configuration_product.EXACT_MARGIN / 10.0
    # limits that put the configuration farthest from double just over 1 in single
    i, j, h = np.unravel_index(np.nanargmax(np.abs(single - double)), single.shape)
    scale = single[i, j, h] / (1.0 + configuration_product.EXACT_MARGIN / 2.0)
    guarded = product(scale, configuration_product.EXACT_MARGIN)
    near = (np.abs(single / scale - 1.0) <= configuration_product.EXACT_MARGIN).any(axis=2)
    assert near[i, j]
    np.testing.assert_allclose(guarded[near], double[near] / scale, rtol=1e-12)
    np.testing.assert_allclose(guarded[~near], single[~near] / scale, rtol=1e-12)


def test_the_accepted_configurations_are_kept_per_model(synthetic_model):
    """The mask does not depend on the sea: kept for the same model object, not another."""
    slews, wires = np.arange(0.0, 360.0, 45.0), np.arange(1.0, 60.0, 4.0)
    first = configuration_product._accepted(synthetic_model, slews, wires, None)
    first[:] = False                                       # the caller's copy only
    again = configuration_product._accepted(synthetic_model, slews, wires, None)
    assert again.any()
    assert np.array_equal(again, configuration_product._accepted_mask(synthetic_model, slews,
                                                                      wires, None))
    other = replace(synthetic_model, tip_height_m=synthetic_model.tip_height_m / 2.0)
    mask = configuration_product._accepted_mask(other, slews, wires, None)
    assert not np.array_equal(mask, again)                 # shorter wires reach the water
    assert np.array_equal(configuration_product._accepted(other, slews, wires, None), mask)

"""The cos-2s exponent of a directional spread (spectral forecasts' dspr)."""

import math

from fc_monitor.assessment.directional import (MAX_SPREADING_S, MIN_SPREAD_S,
                                               spreading_of_spread)
from fc_monitor.errors import SpectrumError
import numpy as np
import pytest


def _spread_deg(s):
    """Return the one-sided circular spread sqrt(2 (1 - m1)) of cos-2s, by quadrature."""
    theta = np.radians(np.arange(-180.0, 180.0, 0.01))
    d = np.abs(np.cos(theta / 2.0)) ** (2.0 * s)
    m1 = abs(np.sum(d * np.exp(1j * theta))) / np.sum(d)
    return math.degrees(math.sqrt(2.0 * (1.0 - m1)))


@pytest.mark.parametrize('s', [1.0, 2.0, 4.0, 10.0, 25.0, 100.0])
def test_the_exponent_of_a_cos_2s_spread_is_its_own(s):
    # the quadrature's 0.01 deg steps: within 1e-6 relative
    assert spreading_of_spread(_spread_deg(s)) == pytest.approx(s, rel=1e-6)


def test_spreads_beyond_cos_2s_range_are_clipped():
    assert spreading_of_spread(0.0) == MAX_SPREADING_S
    assert spreading_of_spread(3.0) == MAX_SPREADING_S          # narrower than s = 100
    assert spreading_of_spread(70.0) == MIN_SPREAD_S == 1.0       # broader than s = 1
    assert spreading_of_spread(120.0) == MIN_SPREAD_S


@pytest.mark.parametrize('bad', [math.nan, math.inf, -1.0])
def test_a_spread_that_is_not_one_is_refused(bad):
    with pytest.raises(SpectrumError, match='directional spread'):
        spreading_of_spread(bad)

"""
The sea as it is: partitions (wind sea, swell) and directional spectra.

A :class:`DirectionalSea` is a set of K long-crested components, each a direction the
waves come from and the share of the sea's elevation spectrum S(omega, theta) that
comes from it (S d theta over its direction bin, m^2 s/rad per rad/s): the quadrature
of the directional integral int int |RAO(omega, theta)|^2 S(omega, theta) d theta d omega
that the response takes. It is made from

- partitions (:class:`SeaPartition`): JONSWAP seas (DNV-RP-C205 3.5.5) each with a mean
  direction and the Longuet-Higgins cos-2s spreading D(theta) = C(s) cos^(2s)((theta -
  theta_m) / 2), C(s) = Gamma(s + 1) / (2 sqrt(pi) Gamma(s + 1/2)) (normalised over the
  circle; DNV-RP-C205 3.5.8.8), on a 5 deg quadrature; no spreading: long-crested;
- a 2-D spectrum S(omega, theta) on N frequencies and M directions (a wave radar's,
  a buoy's, a forecast's), each direction standing for its bin (midpoint rule).

Directions: deg, waves coming FROM, relative to the bow, counter-clockwise (the
``wave_direction`` convention). A partition without a direction has components
relative to its mean: the monitor's heading (or the worst heading) places them
(:meth:`DirectionalSea.at_heading`). Pure: no files, no clock.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

from fc_monitor.assessment.sea_state import check_sea_state
from fc_monitor.assessment.spectrum import (default_omega_grid, jonswap, MAX_BINS,
                                            summarize, WaveSpectrum)
from fc_monitor.errors import SpectrumError
import numpy as np

#: The spreading quadrature's step, deg: 72 directions over the circle.
SPREADING_STEP_DEG = 5.0
#: Directions whose share of a partition is below this (of the largest) are left out.
SPREADING_CUTOFF = 1e-6
#: The largest spreading exponent s (cos-2s): 100 is a swell spread over +-12 deg.
MAX_SPREADING_S = 100.0
#: At most this many partitions in one sea (a wave radar gives 2 to 6).
MAX_PARTITIONS = 16
#: At most this many directions of a 2-D spectrum (1 deg steps), and bins in all.
MAX_DIRECTIONS = 360
MAX_DIRECTIONAL_BINS = 200_000
#: Partitions with a peak period from this are called swell when the sea has several.
SWELL_FROM_TP_S = 10.0


@dataclass(frozen=True)
class SeaPartition:
    """One wave system: JONSWAP Hs, Tp, gamma, where it comes from, how it is spread."""

    hs_m: float
    tp_s: float
    gamma: float = 3.3
    from_deg: float = math.nan        # NaN: not known (the monitor's or the worst heading)
    spreading_s: float = 0.0          # cos-2s exponent; 0: long-crested

    @property
    def known(self) -> bool:
        """Say whether the direction the partition comes from is known."""
        return not math.isnan(self.from_deg)


def check_partition(p: SeaPartition, where: str = 'sea partition') -> SeaPartition:
    """
    Return the partition checked (directions wrapped to [0, 360)), or raise in one sentence.

    Raises
    ------
    SpectrumError
        Hs, Tp or gamma out of range (:func:`check_sea_state`), a direction that is not
        finite (NaN: unknown), a spreading exponent that is not 0 to 100.

    """
    check_sea_state(p.hs_m, p.tp_s, p.gamma,
                    (f'{where} hs', f'{where} tp', f'{where} gamma'))
    direction = p.from_deg
    if not (math.isnan(direction) or (math.isfinite(direction) and abs(direction) <= 1440.0)):
        raise SpectrumError(f'{where}: direction {direction!r} deg is not a finite heading '
                            '(waves from, deg relative to the bow; NaN or none: not known)')
    s = p.spreading_s
    if not (math.isfinite(s) and 0.0 <= s <= MAX_SPREADING_S):
        raise SpectrumError(f'{where}: spreading {s!r} is not a cos-2s exponent from 0 '
                            f'(long-crested) to {MAX_SPREADING_S:g}')
    return SeaPartition(float(p.hs_m), float(p.tp_s), float(p.gamma),
                        direction if math.isnan(direction) else float(direction) % 360.0,
                        float(s))


def spreading_weights(s: float, step_deg: float = SPREADING_STEP_DEG) -> tuple:
    """
    Return the cos-2s quadrature: offsets from the mean direction, deg, and their weights.

    The weights are D(theta_j) Delta theta, normalised to sum to 1 exactly (the sea's Hs
    is kept); offsets whose weight is below :data:`SPREADING_CUTOFF` of the largest are
    left out. s = 0: one direction, weight 1 (long-crested).
    """
    if s <= 0.0:
        return np.zeros(1), np.ones(1)
    offsets = np.arange(-180.0, 180.0, step_deg)
    c = math.gamma(s + 1.0) / (2.0 * math.sqrt(math.pi) * math.gamma(s + 0.5))
    d = c * np.abs(np.cos(np.radians(offsets) / 2.0)) ** (2.0 * s) * math.radians(step_deg)
    keep = d >= SPREADING_CUTOFF * d.max()
    return offsets[keep], d[keep] / d[keep].sum()


def spreading_integral(s: float, step_deg: float = SPREADING_STEP_DEG) -> float:
    """Return the quadrature's sum of D(theta) d theta before normalising (1 if exact)."""
    offsets = np.arange(-180.0, 180.0, step_deg)
    c = math.gamma(s + 1.0) / (2.0 * math.sqrt(math.pi) * math.gamma(s + 0.5))
    return float((c * np.abs(np.cos(np.radians(offsets) / 2.0)) ** (2.0 * s)).sum()
                 * math.radians(step_deg))


#: The broadest spreading a directional spread is read as: s = 1 (spread 57.3 deg).
MIN_SPREAD_S = 1.0


def spreading_of_spread(spread_deg: float) -> float:
    """
    Return the cos-2s exponent of a directional spread (the one-sided circular width).

    The spread sigma of a sea (WAVEWATCH III's and wavespectra's ``dspr``) is
    sqrt(2 (1 - m1)), m1 the length of its first circular moment; cos-2s has
    m1 = s / (s + 1), so s = 2 / sigma^2 - 1 (sigma in rad): the cos-2s of the same first
    moment. Clipped to [:data:`MIN_SPREAD_S`, :data:`MAX_SPREADING_S`]: a spread above
    57.3 deg is taken as s = 1 (narrower: more of the sea from its mean direction), one
    below 8.1 deg (a swell's, or a single direction bin's) as s = 100.

    Raises
    ------
    SpectrumError
        A spread that is not a finite number of 0 deg or more.

    """
    if not (math.isfinite(spread_deg) and spread_deg >= 0.0):
        raise SpectrumError(f'directional spread {spread_deg!r} deg is not a finite width of '
                            '0 deg or more')
    sigma = math.radians(spread_deg)
    if sigma <= 0.0:
        return MAX_SPREADING_S
    return min(max(2.0 / sigma ** 2 - 1.0, MIN_SPREAD_S), MAX_SPREADING_S)


@dataclass(frozen=True, eq=False)
class DirectionalSea:
    """
    A sea from several directions: K long-crested components on one frequency grid.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (n,)
        Angular frequencies, rad/s, increasing.
    from_deg : ndarray, shape (K,)
        Where each component comes from, deg (waves from, relative to the bow,
        counter-clockwise); for a component of unknown direction, its offset from its
        partition's mean.
    known : ndarray of bool, shape (K,)
    density : ndarray, shape (K, n)
        Each component's share of S(omega), m^2 s/rad (S d theta over its bin).
    partitions : tuple of SeaPartition
        What it was made of (empty for a 2-D spectrum).
    source : str

    """

    omega_rad_s: np.ndarray
    from_deg: np.ndarray
    known: np.ndarray
    density: np.ndarray
    partitions: Tuple[SeaPartition, ...] = ()
    source: str = ''

    @property
    def all_known(self) -> bool:
        """Say whether every component's direction is known."""
        return bool(np.all(self.known))

    def omnidirectional(self) -> WaveSpectrum:
        """Return the sea's elevation spectrum summed over directions (Hs, Tp, metrics)."""
        return WaveSpectrum(self.omega_rad_s, self.density.sum(axis=0), self.source)

    def at_heading(self, heading_deg: float) -> 'DirectionalSea':
        """Return the sea with its components of unknown direction around ``heading_deg``."""
        directions = np.where(self.known, self.from_deg, self.from_deg + heading_deg) % 360.0
        parts = tuple(p if p.known else SeaPartition(p.hs_m, p.tp_s, p.gamma,
                                                     float(heading_deg) % 360.0,
                                                     p.spreading_s)
                      for p in self.partitions)
        return DirectionalSea(self.omega_rad_s, directions, np.ones(len(directions), bool),
                              self.density, parts, self.source)

    def dominant_deg(self) -> float:
        """
        Return the sea's main direction, deg: the mean of its highest partition (if known).

        Else (a 2-D spectrum, or a partition of unknown direction) the direction of the
        most energetic component.
        """
        known = [p for p in self.partitions if p.known]
        if known and self.all_known:
            return max(known, key=lambda p: p.hs_m).from_deg
        return float(self.from_deg[int(np.argmax(self.density.sum(axis=1)))])

    def main_component(self) -> int:
        """Return the index of the component at :meth:`dominant_deg` (the most energetic there)."""
        main = self.dominant_deg()
        gap = np.abs((self.from_deg - main + 180.0) % 360.0 - 180.0)
        near = np.flatnonzero(gap <= gap.min() + 1e-9)
        return int(near[np.argmax(self.density[near].sum(axis=1))])

    def description(self) -> str:
        """
        Say what sea this is: "wind sea Hs 1.2 m from 30 deg + swell Hs 0.8 m from 90 deg".

        With several partitions those with Tp of 10 s or more are swell, the others wind
        sea (numbered when there are several of a kind); a spread partition says its s.
        """
        if not self.partitions:
            summary = summarize(self.omnidirectional())
            return (f'directional spectrum Hs {summary.hs_m:.2g} m, Tp {summary.tp_s:.3g} s, '
                    f'mainly from {self.dominant_deg():.0f} deg')
        names = []
        many = len(self.partitions) > 1
        kinds = ['swell' if p.tp_s >= SWELL_FROM_TP_S else 'wind sea' for p in self.partitions]
        for p, kind in zip(self.partitions, kinds):
            number = ''
            if kinds.count(kind) > 1:
                number = f' {kinds[:self.partitions.index(p) + 1].count(kind)}'
            head = f'{kind}{number} ' if many else ''
            where = f'from {p.from_deg:.0f} deg' if p.known else 'from an unknown direction'
            spread = f' spread s={p.spreading_s:g}' if p.spreading_s > 0.0 else ''
            names.append(f'{head}Hs {p.hs_m:.2g} m Tp {p.tp_s:.3g} s {where}{spread}')
        return ' + '.join(names)


def sea_of_partitions(partitions: Sequence[SeaPartition],
                      omega_rad_s: Optional[np.ndarray] = None,
                      source: str = '') -> DirectionalSea:
    """
    Return the directional sea of JONSWAP partitions, each spread by cos-2s.

    ``omega_rad_s``: the grid (default: the generators' for the shortest Tp).

    Raises
    ------
    SpectrumError
        No partition, more than :data:`MAX_PARTITIONS`, or one refused
        (:func:`check_partition`, naming it by its number).

    """
    if not 1 <= len(partitions) <= MAX_PARTITIONS:
        raise SpectrumError(f'{source or "sea"}: {len(partitions)} partitions; expected 1 to '
                            f'{MAX_PARTITIONS}')
    checked = [check_partition(p, f'sea partition {i + 1}') for i, p in enumerate(partitions)]
    omega = default_omega_grid(min(p.tp_s for p in checked)) if omega_rad_s is None else \
        np.asarray(omega_rad_s, dtype=float)
    directions, known, density = [], [], []
    for p in checked:
        s = jonswap(p.hs_m, p.tp_s, p.gamma, omega).s_m2s_rad
        offsets, weights = spreading_weights(p.spreading_s)
        base = p.from_deg if p.known else 0.0
        directions += list((base + offsets) % 360.0 if p.known else offsets)
        known += [p.known] * len(offsets)
        density += [w * s for w in weights]
    text = source or ' + '.join(f'JONSWAP(Hs={p.hs_m:g} m, Tp={p.tp_s:g} s)' for p in checked)
    return DirectionalSea(omega, np.array(directions), np.array(known, dtype=bool),
                          np.array(density), tuple(checked), text)


def direction_bins_deg(directions_deg: np.ndarray) -> np.ndarray:
    """
    Return the width each direction of a 2-D spectrum stands for, deg (midpoint rule).

    Periodic over the circle; a gap wider than the median spacing (a spectrum that
    covers a sector only) counts as the median spacing, so the sector's edges do not
    take the empty rest of the circle.
    """
    order = np.argsort(directions_deg)
    d = np.asarray(directions_deg, dtype=float)[order]
    if len(d) == 1:
        return np.full(1, 360.0)
    gaps = np.diff(np.append(d, d[0] + 360.0))                 # gap after each direction
    cap = float(np.median(gaps))
    gaps = np.minimum(gaps, cap)
    width = (gaps + np.roll(gaps, 1)) / 2.0
    out = np.empty_like(width)
    out[order] = width
    return out


def sea_of_spectrum(omega_rad_s: Sequence[float], from_deg: Sequence[float],
                    density_per_rad: np.ndarray, source: str = '') -> DirectionalSea:
    """
    Return the directional sea of a 2-D spectrum S(omega, theta), m^2 s/rad per rad.

    Parameters
    ----------
    omega_rad_s : sequence, shape (N,)
        Increasing, > 0.
    from_deg : sequence, shape (M,)
        Directions (waves from), deg, distinct after wrapping to [0, 360).
    density_per_rad : ndarray, shape (N, M)
        S(omega, theta) >= 0, m^2 s/rad/rad.
    source : str
        Where it came from, named in errors.

    Raises
    ------
    SpectrumError
        Sizes, directions that repeat or are not finite, densities that are negative or
        not finite, or an omnidirectional spectrum the 1-D checks refuse (bin named).

    """
    where = source or 'directional spectrum'
    omega = np.asarray(omega_rad_s, dtype=float)
    heads = np.asarray(from_deg, dtype=float)
    s = np.asarray(density_per_rad, dtype=float)
    if not (1 <= len(heads) <= MAX_DIRECTIONS):
        raise SpectrumError(f'{where}: {len(heads)} directions; expected 1 to {MAX_DIRECTIONS}')
    if not 3 <= len(omega) <= MAX_BINS or s.shape != (len(omega), len(heads)) or \
            s.size > MAX_DIRECTIONAL_BINS:
        raise SpectrumError(f'{where}: {s.shape} densities for {len(omega)} frequencies and '
                            f'{len(heads)} directions (at most {MAX_BINS} frequencies and '
                            f'{MAX_DIRECTIONAL_BINS} densities)')
    bad = np.flatnonzero(~np.isfinite(heads) | (np.abs(heads) > 1440.0))
    if bad.size:
        raise SpectrumError(f'{where}: direction {bad[0]} is {heads[bad[0]]!r} deg, not a '
                            'finite heading')
    wrapped = heads % 360.0
    if len(np.unique(wrapped)) != len(wrapped):
        raise SpectrumError(f'{where}: a direction is given twice (directions wrap at 360 deg)')
    bad = np.argwhere(~np.isfinite(s) | (s < 0.0))
    if bad.size:
        i, j = bad[0]
        raise SpectrumError(f'{where}: density at frequency bin {i}, direction {j} is '
                            f'{s[i, j]!r}; expected a finite number >= 0')
    width = np.radians(direction_bins_deg(wrapped))
    density = (s * width[None, :]).T                            # (M, N)
    WaveSpectrum(omega, density.sum(axis=0), where)             # the 1-D checks: bins, units
    keep = density.max(axis=1) > 0.0
    return DirectionalSea(omega, wrapped[keep], np.ones(int(keep.sum()), bool), density[keep],
                          (), where)


def sea_of_long_crested(spectrum: WaveSpectrum, from_deg: float = math.nan) -> DirectionalSea:
    """Return a one-directional sea (a long-crested spectrum) as a :class:`DirectionalSea`."""
    known = not math.isnan(from_deg)
    return DirectionalSea(spectrum.omega_rad_s, np.array([from_deg % 360.0 if known else 0.0]),
                          np.array([known]), spectrum.s_m2s_rad[None, :], (), spectrum.source)

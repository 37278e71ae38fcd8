"""
Spectral forecast files for ``fc-monitor window``: SWAN ASCII and WAVEWATCH III netCDF spectra.

The optional extra ``spectra`` (``pip install .[spectra]``: wavespectra, and netCDF4 for
netCDF-4 files) reads them; this is the only module that imports ``wavespectra``. A file
is told from the forecast CSV by its content (:func:`spectral_format`): the netCDF
signature (``CDF`` or HDF5's) is WAVEWATCH III's spectra, a first line starting with
``SWAN`` is SWAN's ASCII spectra; anything else is read as the CSV.

Each time's 2-D spectrum E(f, theta) is split by wavespectra's PTM3 watershed
(``SpecArray.partition.ptm3``: the spectrum's peaks, ordered by Hs, no wind needed) into
at most 16 partitions; each becomes one JONSWAP partition of the forecast:

- ``hs_m``: the partition's Hm0 (``hs``); partitions of less than 1 % of the spectrum's
  variance are left out and the others scaled together so that the sea state's Hs is
  the whole spectrum's;
- ``tp_s``: its peak period (``tp``, the parabola through the discrete peak);
- ``from_deg``: its mean direction (``dm``), where the waves come from, deg clockwise
  from true north: wavespectra's convention ("coming from", nautical), the forecast
  CSV's ``from_deg``; WAVEWATCH III's netCDF gives the direction the waves go to, and
  wavespectra turns it (+180 deg);
- ``spreading_s``: the cos-2s exponent of its directional spread (``dspr``, the spread
  about ``dm``: :func:`fc_monitor.assessment.directional.spreading_of_spread`);
- ``gamma``: the least-squares JONSWAP fit of its frequency spectrum
  (``SpecArray.fit_jonswap``), clipped to [1, 7]; 3.3 where the fit fails. (Not
  ``SpecArray.gamma``, the discrete peak against Pierson-Moskowitz's: on a 10 %
  frequency grid it gave 2.3 to 3.3 for wind seas made with 3.3, the fit 3.2 to 3.3.)

Every partition is then checked as the CSV's are (:func:`fc_monitor.assessment.forecast.
forecast_of_rows`), named by the spectrum's place in the file and its time.
"""

import gc
import importlib.util
import math
import os
from typing import List, Optional, Tuple
import warnings

from fc_monitor.assessment.directional import (check_partition, MAX_PARTITIONS, SeaPartition,
                                               spreading_of_spread)
from fc_monitor.assessment.forecast import (Forecast, forecast_of_rows, MAX_FORECAST_STATES,
                                            utc_text)
from fc_monitor.errors import SpectrumError
import numpy as np

__all__ = ['FORMATS', 'INSTALL_HINT', 'read_spectral_forecast', 'spectral_format']

#: The formats read: (key, what the report calls it).
FORMATS = {'swan': 'SWAN ASCII spectra', 'ww3': 'WAVEWATCH III netCDF spectra'}
INSTALL_HINT = 'install the optional extra spectra (wavespectra): pip install .[spectra]'
#: A partition of less than this share of the spectrum's variance is left out.
MIN_VARIANCE_SHARE = 0.01
#: A spectral forecast file larger than this is refused.
MAX_SPECTRAL_BYTES = 512 << 20
_HDF5 = b'\x89HDF\r\n\x1a\n'


def spectral_format(path: str) -> Optional[str]:
    """
    Return the spectral format of a forecast file by its content ('swan', 'ww3'), or None.

    netCDF (the classic signature ``CDF`` and a version byte 1, 2 or 5, or netCDF-4's HDF5):
    WAVEWATCH III spectra; a first non-blank line starting with ``SWAN``: SWAN ASCII
    spectra. None for anything else (the CSV reader then reads it, or says what is
    wrong), a file that cannot be opened included.
    """
    try:
        with open(path, 'rb') as f:
            head = f.read(512)
    except OSError:
        return None
    classic = head[:3] == b'CDF' and head[3:4] in (b'\x01', b'\x02', b'\x05')
    if head.startswith(_HDF5) or classic:
        return 'ww3'
    if head.lstrip().startswith(b'SWAN'):
        return 'swan'
    return None


def _short(err: BaseException) -> str:
    text = ' '.join(str(err).split()) or type(err).__name__
    return text if len(text) <= 120 else text[:117] + '...'


def _check_swan_header(path: str) -> None:
    """Refuse a SWAN file without time-dependent data (wavespectra would date it now)."""
    with open(path, 'r', encoding='utf-8', errors='replace') as f:
        for _, line in zip(range(200), f):
            word = line.split()[0] if line.split() else ''
            if word == 'TIME':
                return
            if word in ('LONLAT', 'LOCATIONS', 'AFREQ', 'RFREQ'):
                break
    raise SpectrumError(f'forecast {path}: a SWAN spectral file without TIME (time-dependent '
                        'data) has no forecast times')


def _read(path: str, fmt: str):
    """Return the file's spectra E(f, theta) (an xarray DataArray, m^2/Hz/deg), loaded."""
    what = FORMATS[fmt]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')         # its readers' optional dependencies
            import wavespectra
    except ImportError:
        raise SpectrumError(f'forecast {path} holds {what}: {INSTALL_HINT}') from None
    if fmt == 'ww3':
        with open(path, 'rb') as f:
            hdf5 = f.read(8) == _HDF5
        if hdf5 and importlib.util.find_spec('netCDF4') is None:
            raise SpectrumError(f'forecast {path} is a netCDF-4 file: reading it needs '
                                f'netCDF4; {INSTALL_HINT}')
    else:
        _check_swan_header(path)
    failure = None
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        warnings.simplefilter('ignore')
        try:
            if fmt == 'swan':
                dset = wavespectra.read_swan(path)
            else:
                dset = wavespectra.read_ww3([path])
            efth = dset['efth'].load()
            dset.close()
        except Exception as err:  # noqa: B902 - whatever the reader raises on a damaged file
            failure = _short(err)
        gc.collect()        # the file a reader's error left open is closed here, quietly
    if failure is not None:
        raise SpectrumError(f'forecast {path}: not {what} that wavespectra can read '
                            f'({failure})')
    return efth


def _squeezed(efth, path: str, site: Optional[int] = None):
    """Return the spectra as (time, freq, dir) of one site (``site``: 1 the first)."""
    for dim in ('time', 'freq', 'dir'):
        if dim not in efth.dims:
            raise SpectrumError(f'forecast {path}: the spectra have no {dim} dimension')
    if site is not None:
        count = efth.sizes.get('site', 1)
        if not 1 <= site <= count:
            raise SpectrumError(f'--site {site}: forecast {path} has {count} site'
                                f'{"s" if count != 1 else ""} (1 to {count})')
        if 'site' in efth.dims:
            efth = efth.isel(site=site - 1)
    others = {d: n for d, n in efth.sizes.items() if d not in ('time', 'freq', 'dir')}
    several = {d: n for d, n in others.items() if n != 1}
    if several:
        sizes = ', '.join(f'{d} {n}' for d, n in several.items())
        pick = ('--site N picks one' if list(several) == ['site'] else
                'give a file of the lift site only')
        raise SpectrumError(f'forecast {path}: spectra of several sites ({sizes}); one site '
                            f'is read: {pick}')
    efth = efth.squeeze(list(others), drop=True).transpose('time', 'freq', 'dir')
    freq = np.asarray(efth['freq'].values, dtype=float)
    dirs = np.asarray(efth['dir'].values, dtype=float)
    if freq.size < 3 or not (np.all(np.isfinite(freq)) and np.all(np.diff(freq) > 0)
                             and freq[0] > 0):
        raise SpectrumError(f'forecast {path}: the frequencies are not 3 or more increasing '
                            'frequencies above 0 Hz')
    if dirs.size < 4 or not np.all(np.isfinite(dirs)):
        raise SpectrumError(f'forecast {path}: {dirs.size} directions; a directional '
                            'spectrum of 4 or more finite directions is read')
    if efth.sizes['time'] > MAX_FORECAST_STATES:
        raise SpectrumError(f'forecast {path}: more than {MAX_FORECAST_STATES} forecast times')
    return efth


def _times_s(efth, path: str) -> np.ndarray:
    try:
        values = np.asarray(efth['time'].values).astype('datetime64[ns]')
    except (TypeError, ValueError):
        raise SpectrumError(f'forecast {path}: the times are not of the standard (Gregorian) '
                            'calendar') from None
    if np.any(np.isnat(values)):
        raise SpectrumError(f'forecast {path}: a time is missing')
    times = values.astype(np.int64) / 1e9
    for i in range(1, times.size):
        if times[i] <= times[i - 1]:       # one spectrum a time, unlike the CSV's rows
            raise SpectrumError(f'forecast {path} spectrum {i + 1} ({utc_text(times[i])}): '
                                'the time is not after the one before (one spectrum a time, '
                                'in time order)')
    return times


def _partitions(efth):
    """Return (hs, tp, dm, dspr, gamma) of every partition, each (part, time); total hs."""
    with warnings.catch_warnings(), np.errstate(all='ignore'):
        warnings.simplefilter('ignore')
        parts = efth.spec.partition.ptm3(parts=MAX_PARTITIONS)
        spec = parts.spec
        gamma = spec.fit_jonswap(spectra=False)['gamma']
        values = tuple(np.asarray(a.values, dtype=float).reshape(MAX_PARTITIONS, -1)
                       for a in (spec.hs(), spec.tp(), spec.dm(), spec.dspr(), gamma))
        total = np.asarray(efth.spec.hs().values, dtype=float).reshape(-1)
    return values, total


def read_spectral_forecast(path: str, fmt: str, site: Optional[int] = None) -> Forecast:
    """
    Read a spectral forecast file (``fmt`` of :func:`spectral_format`) as partitions.

    ``site``: the site of a file of several stations or locations (1: the first, in the
    file's order); None: the file must hold one.

    Raises
    ------
    SpectrumError
        In one sentence naming the file: wavespectra (or netCDF4) not installed (the extra
        to install); too large; not a file wavespectra reads; spectra of several sites
        without ``site``, or a ``site`` it does not have; not
        directional; a variance density missing, not finite or negative; a time without
        waves; a partition refused as the CSV's are (its spectrum and time named).

    """
    try:
        size = os.path.getsize(path)
    except OSError as err:
        raise SpectrumError(f'forecast {path}: cannot be read ({err.strerror})') from None
    if size > MAX_SPECTRAL_BYTES:
        raise SpectrumError(f'forecast {path}: {size >> 20} MiB; spectral files of at most '
                            f'{MAX_SPECTRAL_BYTES >> 20} MiB are read')
    efth = _squeezed(_read(path, fmt), path, site)
    times = _times_s(efth, path)
    density = np.asarray(efth.values, dtype=float)
    for i in range(density.shape[0]):
        where = f'forecast {path} spectrum {i + 1} ({utc_text(times[i])})'
        if not np.all(np.isfinite(density[i])):
            raise SpectrumError(f'{where}: a variance density is missing or not finite '
                                '(NODATA, the exception value, or the file cut short)')
        if np.any(density[i] < 0.0):
            raise SpectrumError(f'{where}: a variance density is negative (the exception '
                                'value?)')
        if not np.any(density[i] > 0.0):
            raise SpectrumError(f'{where}: no wave energy (a calm is not read: a forecast '
                                'time needs a sea)')
    (hs, tp, dm, dspr, gamma), total = _partitions(efth)
    rows: List[Tuple[int, float, SeaPartition]] = []
    for i, time_s in enumerate(times):
        where = f'forecast {path} spectrum {i + 1} ({utc_text(time_s)})'
        variance = np.where(np.isfinite(hs[:, i]), hs[:, i], 0.0) ** 2
        keep = [k for k in range(MAX_PARTITIONS)
                if variance[k] > 0.0 and variance[k] >= MIN_VARIANCE_SHARE * variance.sum()]
        if not keep or not math.isfinite(total[i]) or total[i] <= 0.0:
            raise SpectrumError(f'{where}: no wave energy (a calm is not read: a forecast '
                                'time needs a sea)')
        scale = total[i] / math.sqrt(sum(variance[k] for k in keep))
        for n, k in enumerate(keep, start=1):
            at = f'{where} partition {n}'
            for name, value in (('Tp', tp[k, i]), ('direction', dm[k, i]),
                                ('spread', dspr[k, i])):
                if not math.isfinite(value):
                    raise SpectrumError(f'{at}: its {name} is not a finite number')
            part = check_partition(SeaPartition(
                float(hs[k, i] * scale), float(tp[k, i]),
                float(min(max(gamma[k, i], 1.0), 7.0)) if math.isfinite(gamma[k, i]) else 3.3,
                float(dm[k, i]) % 360.0, spreading_of_spread(float(dspr[k, i]))), at)
            rows.append((i + 1, float(time_s), part))
    return forecast_of_rows(rows, f'forecast {path}', unit='spectrum')

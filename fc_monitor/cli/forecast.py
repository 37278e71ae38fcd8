"""
The forecast file of ``fc-monitor window``: a CSV of sea partitions at ISO 8601 UTC times.

::

    time_utc,hs_m,tp_s,gamma,from_deg,spreading_s
    2026-12-22T00:00Z,1.1,7.5,3.3,210,4
    2026-12-22T00:00Z,0.6,14,,250,10

One row per partition per forecast time (rows of one time are the partitions of that
sea state, on consecutive rows); ``gamma`` (3.3), ``from_deg`` (waves from, deg clockwise
from true north; empty: not known) and ``spreading_s`` (cos-2s exponent; 0:
long-crested) may be left out or empty. Blank lines and lines starting with # are
skipped. A bad row is refused naming its line. SWAN and WAVEWATCH III spectral files
are told from it by their content and read by :mod:`fc_monitor.cli.forecast_spectra`
(:func:`read_forecast`). The forecast itself is the pure core's
(:mod:`fc_monitor.assessment.forecast`); reading the file and its times is done here.
"""

import csv
from datetime import datetime, timezone
import difflib
import io
import math
from typing import Dict, List, Optional, Tuple

from fc_monitor.assessment.directional import SeaPartition
from fc_monitor.assessment.forecast import Forecast, forecast_of_rows, utc_text
from fc_monitor.cli.forecast_spectra import read_spectral_forecast, spectral_format
from fc_monitor.errors import read_small_text, SpectrumError

__all__ = ['COLUMNS', 'parse_utc', 'read_forecast', 'read_forecast_csv', 'utc_text']

#: The columns of a forecast file: the first three are required.
COLUMNS = ('time_utc', 'hs_m', 'tp_s', 'gamma', 'from_deg', 'spreading_s')
REQUIRED = COLUMNS[:3]
DEFAULTS = {'gamma': 3.3, 'from_deg': math.nan, 'spreading_s': 0.0}
#: A forecast file larger than this is refused (10 days every minute, 16 partitions).
MAX_FORECAST_BYTES = 32 << 20
MAX_ROWS = 250_000


def parse_utc(text: str, what: str) -> float:
    """
    Return an ISO 8601 time as s since the Unix epoch, UTC (no offset: UTC).

    Raises
    ------
    SpectrumError
        Not an ISO 8601 time, in one sentence naming ``what``.

    """
    value = text.strip()
    try:
        moment = datetime.fromisoformat(value)
    except ValueError:
        raise SpectrumError(f'{what} {value[:40]!r} is not an ISO 8601 UTC time (e.g. '
                            '2026-12-22T06:00Z)') from None
    if moment.tzinfo is None:
        moment = moment.replace(tzinfo=timezone.utc)
    return moment.timestamp()


def _header(names: List[str], where: str) -> Dict[str, int]:
    columns: Dict[str, int] = {}
    for i, raw in enumerate(names):
        name = raw.strip()
        if name not in COLUMNS:
            near = difflib.get_close_matches(name, COLUMNS, n=1, cutoff=0.6)
            hint = f'; did you mean {near[0]!r}?' if near else ''
            raise SpectrumError(f'{where}: column {name[:40]!r} is not one of '
                                f'{",".join(COLUMNS)}{hint}')
        if name in columns:
            raise SpectrumError(f'{where}: column {name!r} is given twice')
        columns[name] = i
    for name in REQUIRED:
        if name not in columns:
            raise SpectrumError(f'{where}: column {name!r} is missing (the header is '
                                'time_utc,hs_m,tp_s[,gamma][,from_deg][,spreading_s])')
    return columns


def _number(cell: str, name: str, where: str) -> float:
    text = cell.strip()
    if text == '':
        if name in DEFAULTS:
            return DEFAULTS[name]
        raise SpectrumError(f'{where}: {name} is empty')
    try:
        value = float(text)
    except ValueError:
        raise SpectrumError(f'{where}: {name} {text[:40]!r} is not a number') from None
    if not math.isfinite(value):
        raise SpectrumError(f'{where}: {name} {text[:40]!r} is not a finite number')
    return value


def read_forecast_csv(path: str) -> Forecast:
    """
    Read a forecast file (the module's format).

    Raises
    ------
    SpectrumError
        The file is missing, unreadable, too large, has no header or a bad one, or a row
        is refused: its line named (a time that is not ISO 8601, a number that is not one,
        a partition out of range, a time that goes back, more than 10 days).

    """
    text = read_small_text(path, 'forecast', MAX_FORECAST_BYTES, 'not a forecast of 10 days',
                           SpectrumError)
    columns = None
    rows: List[Tuple[int, float, SeaPartition]] = []
    for number, fields in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not fields or not ''.join(fields).strip() or fields[0].lstrip().startswith('#'):
            continue
        where = f'forecast {path} line {number}'
        if columns is None:
            columns = _header(fields, where)
            continue
        if len(fields) != len(columns):
            raise SpectrumError(f'{where}: {len(fields)} fields; the header has '
                                f'{len(columns)}')
        if len(rows) >= MAX_ROWS:
            raise SpectrumError(f'{where}: more than {MAX_ROWS} rows')
        time_s = parse_utc(fields[columns['time_utc']], f'{where}: time_utc')
        value = {name: _number(fields[i], name, where) for name, i in columns.items()
                 if name != 'time_utc'}
        part = SeaPartition(value['hs_m'], value['tp_s'], value.get('gamma', 3.3),
                            value.get('from_deg', math.nan), value.get('spreading_s', 0.0))
        rows.append((number, time_s, part))
    if columns is None:
        raise SpectrumError(f'forecast {path}: no header line (time_utc,hs_m,tp_s'
                            '[,gamma][,from_deg][,spreading_s])')
    return forecast_of_rows(rows, f'forecast {path}')


def read_forecast(path: str, site: Optional[int] = None) -> Tuple[Forecast, str]:
    """
    Read a forecast file of any format; return it and its format ('csv', 'swan', 'ww3').

    By the file's content (:func:`fc_monitor.cli.forecast_spectra.spectral_format`): netCDF
    is WAVEWATCH III spectra, a first line ``SWAN`` SWAN ASCII spectra, the rest the CSV.
    ``site``: the site of a spectral file of several (1: the first); refused for the CSV.

    Raises
    ------
    SpectrumError
        As :func:`read_forecast_csv` or
        :func:`fc_monitor.cli.forecast_spectra.read_spectral_forecast`.

    """
    fmt = spectral_format(path)
    if fmt is None:
        if site is not None:
            raise SpectrumError(f'--site picks the site of a spectral forecast; forecast '
                                f'{path} is read as the CSV (one site)')
        return read_forecast_csv(path), 'csv'
    return read_spectral_forecast(path, fmt, site), fmt

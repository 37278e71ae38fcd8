"""
``fc-monitor window`` on spectral forecast files (SWAN ASCII, WAVEWATCH III netCDF).

The files are written here from known partitions (the example forecast's, and one sea
of each side): each time's 2-D spectrum E(f, theta) is the sum of its partitions'
JONSWAP (:func:`fc_monitor.assessment.spectrum.jonswap`) times their cos-2s spreading,
on a 10 % frequency grid (0.035 to 0.67 Hz) and 36 directions every 10 deg, as forecast
models give them. SWAN's file is written as SWAN writes it (nautical directions NDIR:
where the waves come from, clockwise from north; m2/Hz/degr); WAVEWATCH III's as its
netCDF point output (``efth`` in m2 s rad-1 against the direction the waves go TO), so
the direction each reader gives is checked against the direction the waves were made
to come from, independently of wavespectra's writers.
"""

import csv
import json
import math
from pathlib import Path

from fc_monitor.assessment.spectrum import jonswap
import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
PLAN = 'config/lift_plan_window_example.yaml'
FREQ_HZ = 0.035 * 1.1 ** np.arange(32)
DIRS_DEG = np.arange(5.0, 360.0, 10.0)
pytest.importorskip('wavespectra', reason='the optional extra spectra (make venv installs it)')
#: every test here runs the command (2 to 20 s): more than pytest.ini's 2 s
pytestmark = pytest.mark.slow


def spectrum(partitions):
    """Return E(f, theta), m^2/Hz/deg, of partitions (hs, tp, gamma, from_deg, s)."""
    e = np.zeros((FREQ_HZ.size, DIRS_DEG.size))
    for hs, tp, gamma, from_deg, s in partitions:
        s_f = jonswap(hs, tp, gamma, 2.0 * math.pi * FREQ_HZ).s_m2s_rad * 2.0 * math.pi
        d = np.abs(np.cos(np.radians(DIRS_DEG - from_deg) / 2.0)) ** (2.0 * s)
        e += np.outer(s_f, d / (d.sum() * 10.0))          # the spreading sums to 1 on the grid
    return e


def write_swan(path, times, spectra, cartesian=False):
    """
    Write SWAN's ASCII spectral file (one location, time-dependent, VaDens).

    Its directions NDIR (nautical: where the waves come from, clockwise from north) or,
    ``cartesian``, CDIR (where they go to, counter-clockwise from east: 270 - nautical).
    """
    lines = ['SWAN   1                                Swan standard spectral file, version',
             '$   Data produced by a test of fc_monitor',
             'TIME                                    time-dependent data',
             '     1                                  time coding option',
             'LONLAT                                  locations in spherical coordinates',
             '     1                                  number of locations',
             '    3.000000   56.000000',
             'AFREQ                                   absolute frequencies in Hz',
             f'{FREQ_HZ.size:6d}                                  number of frequencies']
    lines += [f'{f:11.5f}' for f in FREQ_HZ]
    lines += ['CDIR                                    spectral Cartesian directions in degr'
              if cartesian else
              'NDIR                                    spectral nautical directions in degr',
              f'{DIRS_DEG.size:6d}                                  number of directions']
    lines += [f'{(270.0 - d) % 360.0 if cartesian else d:11.4f}' for d in DIRS_DEG]
    lines += ['QUANT', '     1                                  number of quantities in table',
              'VaDens                                  variance densities in m2/Hz/degr',
              'm2/Hz/degr                              unit',
              '   -0.9900E+02                          exception value']
    for time, e in zip(times, spectra):
        stamp = np.datetime64(time, 's').item()
        lines.append(f'{stamp:%Y%m%d.%H%M%S}                         date and time')
        factor = e.max() / 99999.0
        lines += ['FACTOR', f'{factor:18.8E}']
        lines += [''.join(f'{round(v / factor):6d}' for v in row) for row in e]
    Path(path).write_text('\n'.join(lines) + '\n', encoding='ascii')


def write_ww3(path, times, spectra, fmt='NETCDF4'):
    """Write WAVEWATCH III's netCDF point output: efth(time, station, frequency, direction)."""
    xr = pytest.importorskip('xarray')
    to_deg = (DIRS_DEG + 180.0) % 360.0              # WAVEWATCH III: where the waves go
    efth = np.stack(spectra)[:, None, :, :] * 180.0 / math.pi           # per rad
    dset = xr.Dataset(
        {'efth': (('time', 'station', 'frequency', 'direction'), efth.astype('float32'),
                  {'units': 'm2 s rad-1',
                   'standard_name': 'sea_surface_wave_directional_variance_spectral_density'}),
         'longitude': (('time', 'station'), np.full((len(times), 1), 3.0, 'float32')),
         'latitude': (('time', 'station'), np.full((len(times), 1), 56.0, 'float32'))},
        coords={'time': np.array(times, dtype='datetime64[ns]'), 'station': [1],
                'frequency': ('frequency', FREQ_HZ.astype('float32')),
                'direction': ('direction', to_deg.astype('float32'),
                              {'standard_name': 'sea_surface_wave_to_direction',
                               'units': 'degree'})})
    dset.to_netcdf(path, format=fmt, engine='netcdf4' if fmt == 'NETCDF4' else 'scipy')


def example_forecast():
    """Return the times (datetime64) and partitions of config/forecast_example.csv."""
    times, parts = [], []
    with open(REPO / 'config' / 'forecast_example.csv', encoding='utf-8') as f:
        rows = csv.DictReader(line for line in f if not line.startswith('#'))
        for row in rows:
            t = np.datetime64(row['time_utc'].replace('Z', ''), 'ns')
            p = tuple(float(row[k])
                      for k in ('hs_m', 'tp_s', 'gamma', 'from_deg', 'spreading_s'))
            if times and times[-1] == t:
                parts[-1].append(p)
            else:
                times.append(t)
                parts.append([p])
    return times, parts


def _window(fc_monitor, forecast, *extra):
    out = fc_monitor('window', forecast, '--plan', PLAN, '--heading', '240', '--json', *extra,
                     timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def _csv_of(doc, path):
    """Write the partitions the command read as the forecast CSV (repr: exact floats)."""
    lines = ['time_utc,hs_m,tp_s,gamma,from_deg,spreading_s']
    for state in doc['forecast_partitions']:
        lines += [f"{state['time_utc']},{p['hs_m']!r},{p['tp_s']!r},{p['gamma']!r},"
                  f"{p['from_deg']!r},{p['spreading_s']!r}" for p in state['partitions']]
    Path(path).write_text('\n'.join(lines) + '\n', encoding='utf-8')
    return path


def _angle(a, b):
    return abs((a - b + 180.0) % 360.0 - 180.0)


@pytest.mark.timeout(600)
@pytest.mark.parametrize('kind', ['swan', 'ww3'])
def test_the_window_of_a_spectral_forecast_is_that_of_its_partitions(fc_monitor, tmp_path,
                                                                     kind):
    times, parts = example_forecast()
    spectra = [spectrum(p) for p in parts]
    path = tmp_path / ('forecast.spec' if kind == 'swan' else 'forecast.nc')
    (write_swan if kind == 'swan' else write_ww3)(path, times, spectra)
    doc = _window(fc_monitor, path)
    assert doc['forecast_format'] == kind
    read = doc['forecast_partitions']
    assert len(read) == len(times) == 73
    for state, made in zip(read, parts):
        got = sorted(state['partitions'], key=lambda p: -p['hs_m'])
        made = sorted(made, key=lambda m: -m[0])
        # the sea state's Hs is the spectrum's: within 0.5 % (the written integers, the grid)
        total = math.hypot(*(p[0] for p in made))
        assert math.hypot(*(p['hs_m'] for p in got)) == pytest.approx(total, rel=5e-3)
        # every partition of 3 % of the variance or more is found; a smaller one (the swell
        # under the storm's wind sea, 1.1 %) may be taken into its neighbour's watershed
        assert len(made) >= len(got) >= sum((m[0] / total) ** 2 >= 0.03 for m in made)
        for p, (hs, tp, gamma, from_deg, s) in zip(got, made):
            # each partition: Hs within 3 % of the sea state's Hs (the watershed gives the
            # swell's skirt under the wind sea to the wind sea: 14 % of the swell's Hs),
            # Tp within 3 % (a 10 % frequency grid), where it comes from within 3 deg (the
            # convention of the CSV's from_deg, clockwise from north, waves from), s
            # within a factor 1.25 and gamma within 1 to 7
            assert abs(p['hs_m'] - hs) <= 0.03 * total, (p, hs)
            assert p['tp_s'] == pytest.approx(tp, rel=0.03), (p, tp)
            assert _angle(p['from_deg'], from_deg) <= 3.0, (p, from_deg)
            assert s / 1.25 <= p['spreading_s'] <= s * 1.25, (p, s)
            assert 1.0 <= p['gamma'] <= 7.0
    # the window of the partitions as read (written back as the CSV) is the same, exactly
    same = _window(fc_monitor, _csv_of(doc, tmp_path / 'read.csv'))
    assert same['windows'] == doc['windows'] and same['starts'] == doc['starts']
    # ... and that of the example CSV (the partitions the spectra were made of) within
    # 2 h of windows in all and each window's ends within 2 forecast steps (2 h)
    known = _window(fc_monitor, 'config/forecast_example.csv')
    assert doc['hours'] == pytest.approx(known['hours'], abs=2.0)
    assert len(doc['windows']) == len(known['windows'])
    for w, k in zip(doc['windows'], known['windows']):
        for end in ('start_utc', 'end_utc'):
            gap = abs(np.datetime64(w[end][:-1]) - np.datetime64(k[end][:-1]))
            assert gap <= np.timedelta64(2, 'h'), (w, k)


def _one_sea(tmp_path, partitions=((1.0, 8.0, 3.3, 30.0, 6.0),), hours=6):
    times = [np.datetime64('2026-12-22T00:00', 'ns') + np.timedelta64(h, 'h')
             for h in range(hours)]
    return times, [spectrum(partitions)] * hours


@pytest.mark.timeout(120)
def test_without_the_extra_one_sentence_names_it(fc_monitor, refused, tmp_path):
    times, spectra = _one_sea(tmp_path)
    write_swan(tmp_path / 'f.spec', times, spectra)
    write_ww3(tmp_path / 'f.nc', times, spectra)
    # the interpreter as a machine without the extra has it: importing wavespectra fails
    main = 'from fc_monitor.cli.main import main; sys.exit(main(sys.argv[1:]))'
    for name, path in (('wavespectra', 'f.spec'), ('wavespectra', 'f.nc'), ('netCDF4', 'f.nc')):
        out = fc_monitor('window', tmp_path / path, '--plan', PLAN,
                         python_prefix=f"import sys; sys.modules['{name}'] = None; {main}")
        refused(out, str(tmp_path / path), 'pip install .[spectra]')


def _two_sites(tmp_path):
    """Write a WAVEWATCH III file of two stations: a sea from 30 deg, then from 120 deg."""
    xr = pytest.importorskip('xarray')
    stations = []
    for n, from_deg in ((1, 30.0), (2, 120.0)):
        times, spectra = _one_sea(tmp_path, ((1.0, 8.0, 3.3, from_deg, 6.0),))
        write_ww3(tmp_path / f'station{n}.nc', times, spectra)
        with xr.open_dataset(tmp_path / f'station{n}.nc') as one:
            stations.append(one.assign_coords(station=[n]).load())
    xr.concat(stations, dim='station').to_netcdf(tmp_path / 'sites.nc')
    return tmp_path / 'sites.nc'


def test_site_picks_one_station_of_several(fc_monitor, tmp_path):
    doc = _window(fc_monitor, _two_sites(tmp_path), '--site', '2')
    for state in doc['forecast_partitions']:
        (p,) = state['partitions']
        assert _angle(p['from_deg'], 120.0) <= 1.0, p       # station 2's sea, not 1's


def _swan_text(tmp_path, partitions=((1.0, 8.0, 3.3, 30.0, 6.0),)):
    times, spectra = _one_sea(tmp_path, partitions)
    write_swan(tmp_path / 'good.spec', times, spectra)
    return (tmp_path / 'good.spec').read_text(encoding='ascii')


def _bad_swan(tmp_path):
    text = _swan_text(tmp_path)
    lines = text.splitlines()
    factor = lines.index('FACTOR')
    negative = lines[:factor + 2] + [lines[factor + 2].replace('     0', '   -99', 1)] + \
        lines[factor + 3:]
    return {
        'truncated': (text[:len(text) // 2], ('spectrum 3 (2026-12-22T02:00:00Z)',
                                              'missing', 'cut short')),
        'no time': (text.replace('TIME ', '$    ', 1), ('without TIME',)),
        'negative': ('\n'.join(negative) + '\n', ('spectrum 1 (2026-12-22T00:00:00Z)',
                                                  'negative')),
        'calm': ('\n'.join(lines[:factor] + ['ZERO'] + lines[factor + 2 + FREQ_HZ.size:])
                 + '\n', ('spectrum 1 (2026-12-22T00:00:00Z)', 'no wave energy')),
    }


def _refusal(path, site=None):
    """Return the sentence the window command's forecast reader refuses ``path`` with."""
    from fc_monitor.cli.forecast import read_forecast
    from fc_monitor.errors import SpectrumError
    with pytest.raises(SpectrumError) as err:
        read_forecast(str(path), site)
    return str(err.value)


@pytest.mark.timeout(300)
def test_bad_spectral_files_are_one_sentence_naming_the_file(fc_monitor, refused, tmp_path):
    cases = _bad_swan(tmp_path)
    # a sea steeper than a sea can be: refused as the CSV's (Hs 3 m at Tp 3 s)
    # the second time written again as the third: one spectrum a time
    blocks = _swan_text(tmp_path).split('20261222.')
    blocks[3] = blocks[2]
    cases['twice'] = ('20261222.'.join(blocks), ('spectrum 3 (2026-12-22T01:00:00Z)',
                                                 'not after the one before'))
    cases['steep'] = (_swan_text(tmp_path, ((3.0, 3.0, 3.3, 30.0, 6.0),)),
                      ('spectrum 1 (2026-12-22T00:00:00Z) partition 1',
                       'steeper than a sea can be'))
    sites = _two_sites(tmp_path)
    (tmp_path / 'junk.nc').write_bytes(b'CDF\x01' + b'\x00\x07junk' * 40)
    refusals = []                          # (path, --site, the words the sentence names)
    for name, (text, words) in cases.items():
        path = tmp_path / f'{name.replace(" ", "_")}.spec'
        path.write_text(text, encoding='ascii')
        refusals.append((path, None, (str(path),) + words))
    refusals += [
        (sites, None, (str(sites), 'several sites (site 2)', '--site N picks one')),
        (sites, 3, ('--site 3', str(sites), 'has 2 sites (1 to 2)')),
        ('config/forecast_example.csv', 1, ('--site picks the site of a spectral forecast',
                                            'read as the CSV')),
        (tmp_path / 'junk.nc', None, (str(tmp_path / 'junk.nc'),
                                      'not WAVEWATCH III netCDF spectra'))]
    # the reader's sentence for each (in this process: wavespectra, 2 s of CPU to import,
    # imported once, not once per command) ...
    for path, site, words in refusals:
        said = _refusal(REPO / path if isinstance(path, str) else path, site)
        assert '\n' not in said and all(w in said for w in words), (said, words)
    # ... and as typed, the command's: that sentence alone, exit 2 (the SWAN file cut short,
    # a file of several sites, a site it does not have)
    for path, site, words in (refusals[0], refusals[-4], refusals[-3]):
        extra = () if site is None else ('--site', str(site))
        refused(fc_monitor('window', path, '--plan', PLAN, *extra), *words)


@pytest.mark.timeout(300)
@pytest.mark.parametrize('kind', ['swan-ndir', 'swan-cdir', 'ww3'])
def test_a_sea_from_the_north_east_is_read_from_the_north_east(fc_monitor, tmp_path, kind):
    # where the waves come from, clockwise from north, in every file's own convention:
    # SWAN's NDIR (the same), CDIR (going to, counter-clockwise from east), WAVEWATCH
    # III's netCDF (going to, clockwise from north); two seas 90 deg apart, to tell a
    # turned or mirrored direction from the right one
    times, spectra = _one_sea(tmp_path, ((1.0, 6.0, 3.3, 30.0, 6.0),
                                         (0.6, 12.0, 3.3, 120.0, 20.0)))
    path = tmp_path / ('f.nc' if kind == 'ww3' else 'f.spec')
    if kind == 'ww3':
        write_ww3(path, times, spectra, fmt='NETCDF3_64BIT')    # netCDF-3: scipy reads it
    else:
        write_swan(path, times, spectra, cartesian=kind == 'swan-cdir')
    doc = _window(fc_monitor, path)
    for state in doc['forecast_partitions']:
        got = sorted(state['partitions'], key=lambda p: p['tp_s'])
        assert [round(p['tp_s']) for p in got] == [6, 12]
        assert _angle(got[0]['from_deg'], 30.0) <= 1.0 and _angle(got[1]['from_deg'],
                                                                  120.0) <= 1.0, got

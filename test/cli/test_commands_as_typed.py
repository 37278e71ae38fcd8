"""
The commands of issue 21, tried as a newcomer types them: each refusal, output and picture.

An unknown option names the nearest one of its command; ``replay --summary`` follows the
output convention and names every bag by its absolute path; ``report`` of a ``--jobs``
output folder draws each bag on its own; ``limits --plot`` names every heading in a colour
of its own; ``sweep --plot`` grades a model with wave excitation as the live alert does
(the predicted utilisation), takes ``--heading`` and marks where two modes exchange
labels; ``report`` names the modes as the model does, says a constant sea once and draws
a live log to its end.
"""

import csv
import html
import io
import json
from pathlib import Path
import re
import shutil

from fc_monitor.assessment import Level
import pytest

ROOT = Path(__file__).resolve().parents[2]
BAGS = ROOT / 'bags'
PAPER = ROOT / 'config' / 'omae2011_barge.yaml'


# --- an unknown option ------------------------------------------------------------------

@pytest.mark.parametrize('args, nearest', [
    (['limits', '--plot', 'l.png', '--hedaing', '30'], '--heading'),
    (['sweep', '--hs', '2', '--tp', '9', '--plot', 's.png', '--hedaing', '30'], '--heading'),
    (['modes', '--slw', '90'], '--slew'),
    (['replay', 'bags/sensor_dropout.mcap', '--sumary', 'x.csv'], '--summary'),
    (['sweeep'], 'sweep'),
    (['modes', '--formulation', 'papr'], 'paper'),
], ids=lambda v: ' '.join(v) if isinstance(v, list) else v)
def test_an_unknown_option_names_the_nearest_of_its_command(
        fc_monitor, refused, tmp_path, args, nearest):
    out = fc_monitor(*args)
    refused(out, f'did you mean {nearest}?')
    command = args[0] if args[0] != 'sweeep' else ''
    assert out.stderr.startswith(f'fc-monitor {command}'.rstrip() + ': error: ')
    assert not (tmp_path / 'l.png').exists()


def test_an_unknown_word_without_a_near_option_is_refused_as_before(fc_monitor, refused):
    out = fc_monitor('modes', '--xyzzy')
    refused(out, 'unrecognized arguments: --xyzzy', '(see fc-monitor modes --help)')
    assert 'did you mean' not in out.stderr


# --- replay --summary ---------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.timeout(180)
@pytest.mark.parametrize('jobs', [[], ['--jobs', '1']], ids=['one recording', 'jobs'])
def test_replay_summary_is_never_replaced_without_force_and_names_bags_absolutely(
        fc_monitor, refused, tmp_path, jobs):
    data = tmp_path / 'data'
    data.mkdir()
    shutil.copy(BAGS / 'sensor_dropout.mcap', data / 'drop.mcap')
    work = tmp_path / 'work'
    work.mkdir()
    # relative, with a detour: the file names the bag as it is, from anywhere
    args = ('replay', '../data/./../data/drop.mcap', '--no-advice', *jobs,
            '--summary', 'out/fleet.csv')
    first = fc_monitor(*args, cwd=work)
    assert first.returncode == 0, first.stderr
    summary = work / 'out' / 'fleet.csv'                   # its folder made
    rows = list(csv.DictReader(io.StringIO(summary.read_text(encoding='utf-8'))))
    assert rows and {r['bag'] for r in rows} == {str(data / 'drop.mcap')}
    before = summary.read_bytes()
    again = fc_monitor(*args, cwd=work)
    refused(again, f'--summary {Path("out/fleet.csv")}', 'exists already', '--force')
    assert summary.read_bytes() == before
    forced = fc_monitor(*args, '--force', cwd=work)
    assert forced.returncode == 0, forced.stderr
    assert summary.read_bytes() == before                  # the same replay, the same file
    assert sorted(p.name for p in summary.parent.iterdir()) == ['fleet.csv']   # no temporary
    refused(fc_monitor('replay', '../data/drop.mcap', '--summary', 'fleet.txt', cwd=work),
            "--summary: 'fleet.txt' must end in .csv")


# --- report of a --jobs folder ------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.timeout(180)
def test_report_of_a_jobs_folder_draws_each_bag_on_a_page_of_its_own(fc_monitor, tmp_path):
    out = tmp_path / 'decisions'
    done = fc_monitor('replay', BAGS / 'sensor_dropout.mcap', BAGS / 'roll_sea_slew.mcap',
                      '--config', PAPER, '--jobs', '1', '--out', out)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in out.iterdir()) == ['roll_sea_slew.mcap',
                                                     'sensor_dropout.mcap']
    page = tmp_path / 'report.html'
    report = fc_monitor('report', out, '--out', page)
    assert report.returncode == 0, report.stderr
    assert report.stdout.startswith(f'wrote {page}: 2 decision logs')
    text = page.read_text(encoding='utf-8')
    sections = re.findall(r'<h2>(.*?)</h2>\n<p>(.*?)</p>', text)
    assert [Path(html.unescape(name)).name for name, _ in sections] == [
        'roll_sea_slew.mcap', 'sensor_dropout.mcap']
    # each its own recording: minutes long, not the hours between the two bags
    for _, subtitle in sections:
        seconds = float(re.search(r', ([0-9.]+) s, sea', html.unescape(subtitle)).group(1))
        assert seconds < 200.0, subtitle
    png = tmp_path / 'report.png'
    assert fc_monitor('report', out, '--out', png).returncode == 0
    assert sorted(p.name for p in tmp_path.glob('report*.png')) == [
        'report-1-roll_sea_slew.png', 'report-2-sensor_dropout.png', 'report.png']


# --- limits --plot: any number of headings ------------------------------------------------

def _svg_groups(svg: str, prefix: str):
    """Return {gid: text of the group} of an SVG matplotlib wrote (gids are group ids)."""
    return {m.group(1): m.group(2) for m in re.finditer(
        rf'<g id="({prefix}-\d+)">(.*?)</g>', svg, flags=re.DOTALL)}


@pytest.mark.slow
@pytest.mark.timeout(120)
def test_limits_names_every_heading_in_a_colour_of_its_own(fc_monitor, tmp_path):
    headings = [str(h) for h in range(0, 360, 30)]            # 12: more than 8 colours
    plot = tmp_path / 'limits.svg'
    out = fc_monitor('limits', '--heading', *headings, '--plot', plot, '--json')
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    svg = plot.read_text(encoding='utf-8')
    lines = _svg_groups(svg, 'heading')
    colours = [re.search(r'stroke: (#[0-9a-f]{6})', lines[f'heading-{i}']).group(1)
               for i in range(len(headings))]
    assert len(set(colours)) == len(headings), colours        # 30 and 270 deg no longer alike
    labels = [re.sub(r'<[^>]+>', '', t).strip() for t in _svg_groups(svg, 'label').values()]
    named = [name for label in labels for name in label.removesuffix(' deg').split(', ')]
    assert sorted(named, key=float) == headings               # every heading, once
    # one label for headings whose lines end together (the barge is symmetric)
    ends = {h['heading_deg']: [v for v in h['allowable_hs_m'] if v is not None][-1]
            for h in doc['headings']}
    for label in labels:
        together = [ends[float(n)] for n in label.removesuffix(' deg').split(', ')]
        assert max(together) - min(together) < 0.03, (label, together)


# --- sweep --plot: graded as the live alert is --------------------------------------------

@pytest.mark.timeout(120)
def test_sweep_plot_of_a_model_with_excitation_is_graded_by_the_predicted_utilisation(
        fc_monitor, tmp_path):
    plot = tmp_path / 'campbell.svg'
    out = fc_monitor('sweep', '--hs', '1', '--tp', '9', '--heading', '0', '--step', '10',
                     '--plot', plot)
    assert out.returncode == 0, out.stderr
    counts = dict(re.findall(r'(OK|WARN|ERROR) (\d+)', out.stdout))
    below, total = map(int, re.search(r'below 1 in (\d+) of (\d+) configurations',
                                      out.stdout).groups())
    assert 'waves from 0 deg)' in out.stdout
    # the strip says what the utilisation beside it says: ERROR wherever it is 1 or more
    assert int(counts['ERROR']) == total - below and total == 37
    assert int(counts['OK']) + int(counts['WARN']) == below
    svg = plot.read_text(encoding='utf-8')
    assert 'levels: predicted utilisation' in svg and 'waves from 0 deg' in svg
    # the two pendulum modes exchange labels over the stern: marked, and said
    assert 'id="mode-0-label-change"' in svg and 'labels exchange' in svg
    assert '(longitudinal at ' in svg


@pytest.mark.slow
def test_sweep_heading_needs_a_sea_and_a_model_with_excitation(fc_monitor, refused, tmp_path):
    refused(fc_monitor('sweep', '--heading', '30', '--plot', tmp_path / 'a.png'),
            '--heading', '--hs')
    refused(fc_monitor('sweep', '--config', PAPER, '--hs', '1.5', '--tp', '15.5',
                       '--heading', '30', '--plot', tmp_path / 'b.png'),
            '--heading 30', 'no wave excitation data')
    refused(fc_monitor('sweep', '--heading', '30'), '--heading', '--plot')
    assert not list(tmp_path.iterdir())


def test_campbell_levels_of_a_utilisation_are_the_alerts(tmp_path):
    from fc_monitor.plots.campbell import utilisation_levels
    levels = utilisation_levels([0.2, 0.7, 0.99, 1.0, 16.6, float('nan')], 0.7)
    assert list(levels) == [Level.OK, Level.WARN, Level.WARN, Level.ERROR, Level.ERROR,
                            Level.STALE]


# --- report: the modes by name, the sea, the whole log ------------------------------------

@pytest.mark.slow
@pytest.mark.timeout(120)
def test_report_names_the_modes_says_a_constant_sea_once_and_keeps_titles_clear(
        fc_monitor, tmp_path):
    log = tmp_path / 'drop.mcap'
    done = fc_monitor('replay', BAGS / 'sensor_dropout.mcap', '--no-advice', '--out', log)
    assert done.returncode == 0, done.stderr
    page = tmp_path / 'r.html'
    out = fc_monitor('report', log, '--out', page)
    assert out.returncode == 0, out.stderr
    subtitle = re.search(r'<p>(.*?)</p>', page.read_text(encoding='utf-8')).group(1)
    assert subtitle.endswith('sea Hs 0.45 m, Tp 5.0 s'), subtitle   # one sea, said once

    from fc_monitor.cli.report_log import mode_labels, titles
    from fc_monitor.model import Configuration, load_model, solve
    from fc_monitor.plots.timeline import timeline_figure
    from fc_monitor.replay.log_series import read_decisions
    series = read_decisions(str(log))
    names = mode_labels(series)
    first = solve(load_model(), Configuration(float(series.slew_deg[0]),
                                              float(series.wire_length_m[0])))
    assert [n.split(' (')[0] for n in names] == [m.label for m in first.modes]
    figure, _ = timeline_figure(series, *titles(series), names)
    legend = [t.get_text() for ax in figure.axes if ax.get_legend()
              for t in ax.get_legend().get_texts()]
    assert f'1 {names[0]}' in legend and 'mode 1' not in legend
    # every panel's legend (its title) clear of the tick labels of the panel above
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    panels = sorted((ax for ax in figure.axes if ax.get_legend()),
                    key=lambda ax: -ax.get_position().y0)
    for above, below in zip(panels, panels[1:]):
        ticks = above.get_tightbbox(renderer)
        legend = below.get_legend().get_window_extent(renderer)
        assert legend.y1 < ticks.y0, (below.get_legend().get_title().get_text(), legend,
                                      ticks)


@pytest.mark.timeout(60)
def test_report_draws_a_live_log_to_its_end(fc_monitor, tmp_path):
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from fc_monitor.log import DecisionLog
    from fc_monitor.ros.outputs import OUTPUTS
    t0 = 1_700_000_000 * 10**9
    folder = tmp_path / 'run'
    # a node whose inputs stopped after 5 s: STALE, then /diagnostics every second to 60 s
    with DecisionLog(folder, flush_period_s=None, custom_data={'model': 'x'}) as log:
        for key in ('resonance_alert', 'diagnostics'):
            topic = OUTPUTS[key]
            name = topic.name.replace('~/', '/fc_monitor/')
            log.add_topic(name, topic.type_name, topic.qos)
        alert = OUTPUTS['resonance_alert'].name.replace('~/', '/fc_monitor/')
        for t_s, level, text in ((0, 0, 'Within limits.'), (5, 3, 'Assessment stale.')):
            log.write(alert, DiagnosticStatus(level=bytes([level]), name='fc_monitor: resonance',
                                              message=text), t0 + t_s * 10**9)
        for t_s in range(61):
            array = DiagnosticArray()
            array.header.stamp = Time(sec=t_s)
            log.write('/diagnostics', array, t0 + t_s * 10**9)
    out = fc_monitor('report', folder, '--out', tmp_path / 'r.png')
    assert out.returncode == 0, out.stderr
    assert f'wrote {tmp_path / "r.png"}: 60.0 s of {folder}' in out.stdout

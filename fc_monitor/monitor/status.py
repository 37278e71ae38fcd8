"""
The monitor's status texts: ``fc_monitor: inputs`` and ``fc_monitor: model``, in words.

Pure functions of what the monitor knows (its ledger, its settings, its modes, what the
adapter reports of the transport), so that the node and replay say the same thing. The
operator's alert, ``fc_monitor: resonance``, is the decision's own sentence (the monitor).
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from fc_monitor.assessment import AlarmThresholds, Level
from fc_monitor.assessment.alarm import seconds_text
from fc_monitor.model import CraneModel, ModalResult
from fc_monitor.model.checks import load_mass_warning
from fc_monitor.monitor.ledger import bounded, InputLedger

#: Diagnostic status names; the common prefix groups them in diagnostic_aggregator.
STATUS_RESONANCE = 'fc_monitor: resonance'
STATUS_INPUTS = 'fc_monitor: inputs'
STATUS_MODEL = 'fc_monitor: model'
#: A rejected message keeps the inputs status at WARN for this long, s.
REJECTION_WARN_S = 60.0
#: What the alert is driven by (key ``alert_basis`` of the alert and the model status).
BASIS_UTILISATION = 'predicted response utilisation'
BASIS_RESONANCE = 'resonance metrics (the model file has no wave excitation data)'
#: Which sea the decisions use (key ``sea_source`` of the alert and the inputs status,
#: issue 24): the wave inputs', or the one estimated from the barge's motion (the
#: ship as a wave buoy, docs/measured.md) while no wave spectrum is fresh.
SEA_MEASURED = 'wave spectrum'
SEA_ESTIMATED = 'sea estimated from barge motion'


@dataclass(frozen=True)
class Status:
    """One ``diagnostic_msgs/DiagnosticStatus``, without ROS."""

    level: Level
    name: str
    message: str
    hardware_id: str
    values: Tuple[Tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Transport:
    """What the adapter sees of the inputs' transport (never reaches the core otherwise)."""

    level: Level = Level.OK
    problems: Tuple[str, ...] = ()
    values: Tuple[Tuple[str, str], ...] = ()

    @classmethod
    def bounded(cls, level: Level, problems: Sequence[str],
                values: Sequence[Tuple[str, str]]) -> 'Transport':
        """Return the report with at most 8 problems and 48 values, each cut short."""
        # (48: six per input, five inputs with wave_forecast, and the decisions' own)
        return cls(level, tuple(bounded(p) for p in problems[:8]),
                   tuple((k, bounded(v)) for k, v in values[:48]))


def waiting_for(ledger: InputLedger, joint_state_topic: str, spectrum_topic: str,
                sea_estimated: bool = False) -> list:
    """
    Return what the monitor still waits for (phrases), before its first decision.

    ``sea_estimated``: a sea estimated from the barge's motion stands in for the spectrum.
    """
    waiting = []
    if ledger.last_time_s('joint_states') is None:
        waiting.append(f'crane joint states on {joint_state_topic}')
    if ledger.sea_time_s() is None and not sea_estimated:
        waiting.append(f'a wave spectrum on {spectrum_topic}')
    return waiting


def inputs_status(ledger: InputLedger, thresholds: AlarmThresholds, time_s: float,
                  waiting: Sequence[str], heading: Optional[Tuple[Optional[float], str]],
                  transport: Transport, hardware_id: str, sea_source: str = '') -> Status:
    """
    Return ``fc_monitor: inputs``: the inputs' ages, counts, refusals and transport.

    ``heading``: (heading deg or None for the worst, its source) when the monitor
    predicts a response (the wave direction is then an input too), else None.
    ``sea_source``: which sea the decisions use, once a sea estimated from the barge's
    motion has come ('' before): :data:`SEA_MEASURED`, or a phrase that starts with
    :data:`SEA_ESTIMATED`; a stale wave spectrum is then a WARN, not STALE (the estimate
    stands in).
    """
    t = thresholds
    values = []
    problems = []
    level = Level.OK
    estimated = sea_source.startswith(SEA_ESTIMATED)
    stale_sea = Level.WARN if estimated else Level.STALE
    if sea_source:
        values.append(('sea_source', sea_source))
        if estimated:
            problems.append(f'{sea_source} in use: no wave spectrum is fresh')
    partitions = ledger.stats['wave_partitions'].received > 0
    # with partitions too, the sea is as old as the newest of the two (checked below)
    inputs = [('joint_states', t.configuration_max_age_s),
              ('wave_spectrum', None if partitions else t.spectrum_max_age_s)]
    if partitions:
        inputs.append(('wave_partitions', None))
        sea_age = time_s - ledger.sea_time_s()
        values.append(('sea_age_s', f'{sea_age:.3g}'))
        if sea_age > t.spectrum_max_age_s:
            level = max(level, stale_sea)
            problems.append(f'the sea (wave spectrum or partitions) {seconds_text(sea_age)} '
                            f'old (limit {seconds_text(t.spectrum_max_age_s)})')
    if heading is not None:                 # optional, no age limit (held)
        inputs.append(('wave_direction', None))
        value, source = heading
        values += [('heading_deg', 'worst' if value is None else f'{value:.6g}'),
                   ('heading_source', source)]
    for name, limit_s in inputs:
        stats = ledger.stats[name]
        words = name.replace('_', ' ')
        age = ledger.age_s(name, time_s)
        values += [(f'{name}_received', str(stats.received)),
                   (f'{name}_rejected', str(stats.rejected)),
                   (f'{name}_age_s', 'none' if age is None else f'{age:.3g}'),
                   (f'{name}_max_age_s', 'none' if limit_s is None else f'{limit_s:g}'),
                   (f'{name}_last_rejection', stats.last_rejection)]
        if age is not None and limit_s is not None and age > limit_s:
            level = max(level, stale_sea if name == 'wave_spectrum' else Level.STALE)
            problems.append(f'{words} {seconds_text(age)} old (limit {seconds_text(limit_s)})')
        if (stats.last_rejection_time_s is not None
                and 0.0 <= time_s - stats.last_rejection_time_s <= REJECTION_WARN_S):
            level = max(level, Level.WARN)
            problems.append(f'rejected {stats.rejected} {words} message(s), latest: '
                            f'{stats.last_rejection}')
        if name == 'joint_states':
            values.append((f'{name}_stamped_ahead', str(stats.ahead)))
        if (stats.last_ahead_time_s is not None
                and 0.0 <= time_s - stats.last_ahead_time_s <= REJECTION_WARN_S):
            level = max(level, Level.WARN)
            problems.append(f"{stats.ahead} {words} message(s) stamped ahead of the node's "
                            f'clock (latest by {seconds_text(stats.last_ahead_s)}): suspect, '
                            f'check the clocks')
    values.append(('clock_jumps_back', str(ledger.clock_jumps)))
    jump = ledger.last_jump
    if jump is not None and 0.0 <= time_s - jump[0] <= REJECTION_WARN_S:
        level = max(level, Level.WARN)
        problems.append(f'the clock stepped back {seconds_text(jump[1])}; input ages are '
                        f'measured from the jump')
    values += transport.values
    if transport.problems:
        level = max(level, transport.level)
        problems += transport.problems
    if waiting:
        level = Level.STALE
        problems.insert(0, f'waiting for {" and ".join(waiting)}')
    message = '; '.join(problems) + '.' if problems else 'Inputs fresh.'
    return Status(level, STATUS_INPUTS, message[0].upper() + message[1:], hardware_id,
                  tuple(values))


def model_status(model: CraneModel, modes: Optional[ModalResult], formulation: str,
                 basis: str, errors: Sequence[Tuple[str, str]],
                 counts: Sequence[Tuple[str, str]], config_warnings: Sequence[str]) -> Status:
    """
    Return ``fc_monitor: model``: the model, the configuration solved, what failed.

    ``errors``: (key, sentence) of the model's, the log's and the prediction's errors
    ('' when none); ``counts``: key-values such as the recomputes.
    """
    values = [('model', model.name), ('model_file', model.source),
              ('formulation', formulation), ('alert_basis', basis)]
    values += list(errors) + list(counts)
    warning = load_mass_warning(model, None if modes is None else modes.immersion_m)
    values.append(('model_warning', warning))
    m = modes
    if m is not None:
        values += [('slew_deg', f'{m.slew_deg:.6g}'),
                   ('wire_length_m', f'{m.wire_length_m:.6g}'),
                   ('immersion_m', f'{m.immersion_m:.6g}'),
                   ('natural_frequencies_rad_s',
                    ' '.join(f'{x.omega_rad_s:.6g}' for x in m.modes))]
    failed = [text for _, text in errors if text]
    if failed:
        message = '; '.join(failed)
        if m is not None:
            message += (f' (keeping the modes of slew {m.slew_deg:.1f} deg, wire '
                        f'{m.wire_length_m:.2f} m)')
        return Status(Level.ERROR, STATUS_MODEL, message, model.hardware_id, tuple(values))
    warnings = [bounded(w) for w in config_warnings[:8]]
    if warnings:
        values.append(('warnings', str(len(config_warnings))))
    if m is None:
        return Status(Level.WARN if warnings else Level.STALE, STATUS_MODEL,
                      '; '.join(warnings + [f'{model.name}: no configuration yet.']),
                      model.hardware_id, tuple(values))
    text = (f'{model.name}: {len(m.modes)} modes at slew {m.slew_deg:.1f} deg, '
            f'wire {m.wire_length_m:.2f} m; alerts on {basis}.'
            + (f' {warning}.' if warning else ''))
    return Status(Level.WARN if warnings or warning else Level.OK, STATUS_MODEL,
                  '; '.join(warnings + [text]), model.hardware_id, tuple(values))

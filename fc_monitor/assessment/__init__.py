"""Resonance assessment: wave spectrum and modes to an operator's decision (pure core)."""

from fc_monitor.assessment.alarm import (
    AlarmState, AlarmThresholds, Level, mode_levels, stale_inputs, update_alarm)
from fc_monitor.assessment.decision import (
    assess, Decision, key_values, operator_message, with_advice)
from fc_monitor.assessment.metrics import (
    barge_transfer, MetricArrays, MetricSettings, mode_metric_arrays, mode_metrics, ModeMetrics,
    response_squared)
from fc_monitor.assessment.resonance_advice import Advice, advise, Refusal, REFUSED
from fc_monitor.assessment.spectrum import (
    default_omega_grid, jonswap, LAYOUT_HZ, LAYOUT_OMEGA, pierson_moskowitz, SpectrumSummary,
    summarize, WaveSpectrum)

__all__ = [
    'Advice', 'advise', 'AlarmState', 'AlarmThresholds', 'assess', 'barge_transfer', 'Decision',
    'default_omega_grid', 'jonswap', 'key_values', 'LAYOUT_HZ', 'LAYOUT_OMEGA', 'Level',
    'MetricArrays', 'MetricSettings', 'mode_levels', 'mode_metric_arrays', 'mode_metrics',
    'ModeMetrics', 'operator_message', 'pierson_moskowitz', 'REFUSED', 'Refusal',
    'response_squared', 'SpectrumSummary', 'stale_inputs', 'summarize', 'update_alarm',
    'WaveSpectrum', 'with_advice',
]

"""fc_monitor: onboard resonance monitor for floating cranes (OMAE2011-49303)."""

__version__ = '0.1.0'

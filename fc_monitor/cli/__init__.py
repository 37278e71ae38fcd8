"""The ``fc-monitor`` command line: thin adapters over the model and decision cores."""

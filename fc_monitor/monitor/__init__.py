"""The live monitor's decisions as a pure core: inputs in, outputs out, time passed in."""

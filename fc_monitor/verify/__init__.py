"""
Verification of the linear model by an independent multibody engine (MuJoCo).

The same crane (barge + inextensible wire + partly immersed pile) is built in
MuJoCo from a model file and a configuration (:mod:`fc_monitor.verify.engine`),
linearized there and run nonlinearly in free decay, and compared with the
linear model (:mod:`fc_monitor.verify.compare`). MuJoCo is the optional extra
``pip install .[verify]``; only this package imports it, and only when a model
is generated.
"""

from fc_monitor.errors import FcMonitorError


class VerificationError(FcMonitorError, ValueError):
    """A model the MuJoCo generator cannot represent, or MuJoCo missing."""

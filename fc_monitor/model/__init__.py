"""The paper's linearized barge + wire + load model (pure numpy/scipy, no ROS, no clock)."""

from fc_monitor.model.configuration import Configuration, geometry, Geometry
from fc_monitor.model.matrices import DOF_NAMES, mass_matrix, stiffness_matrix
from fc_monitor.model.modelfile import CraneModel, default_model_path, load_model
from fc_monitor.model.modes import (FORMULATIONS, Mode, ModalResult, ModeBatch, solve,
                                    solve_batch)

__all__ = [
    'Configuration', 'CraneModel', 'DOF_NAMES', 'FORMULATIONS', 'Geometry', 'Mode',
    'ModalResult', 'ModeBatch', 'default_model_path', 'geometry', 'load_model',
    'mass_matrix', 'solve', 'solve_batch', 'stiffness_matrix',
]

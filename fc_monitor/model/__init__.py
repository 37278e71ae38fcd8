"""The paper's linearized barge + wire + load model (pure numpy/scipy, no ROS, no clock)."""

from fc_monitor.model.configuration import Configuration, Geometry, geometry
from fc_monitor.model.matrices import DOF_NAMES, mass_matrix, stiffness_matrix
from fc_monitor.model.modelfile import CraneModel, default_model_path, load_model, model_from_dict
from fc_monitor.model.modes import FORMULATIONS, ModalResult, Mode, ModeBatch, solve, solve_batch

__all__ = [
    'Configuration', 'CraneModel', 'DOF_NAMES', 'FORMULATIONS', 'Geometry', 'Mode',
    'ModalResult', 'ModeBatch', 'default_model_path', 'geometry', 'load_model',
    'mass_matrix', 'model_from_dict', 'solve', 'solve_batch', 'stiffness_matrix',
]

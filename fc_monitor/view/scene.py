"""
The crane in 3-D for the operator's view: barge, boom, wire and load, and the envelope.

Pure geometry: the positions are those of the model's configuration rule
(:func:`fc_monitor.model.geometry`: boom tip P^C, wire p^W, hook offset p^L; a test
holds them equal), in the barge frame of the model file (x forward, y to port, z up,
origin at CG^C), worked out here without the load's mass matrices. The scene
is a record shaped as ``foxglove.SceneUpdate`` (its field names, plain dicts), which
:mod:`fc_monitor.view.sdk` turns into the SDK's message.

What is drawn to scale and what is a sketch:

- the hull is a box with the model's waterplane area, A = C33 / (rho g); its length
  over breadth is sqrt(C55 / C44) (a box's waterplane inertias, L^2 / B^2, when the
  BG term of roll and pitch is small: 78.98 x 30.81 m for the consistent model's
  78.5 x 31 m box); its draught is the surge mass over rho A (the surge added mass
  makes it some 3 % deep) and its freeboard is drawn equal to the draught (the model
  file does not hold it);
- the boom is a straight line from the slew axis on deck to the boom tip; the wire runs
  from the tip to the hook; the load is a cylinder of the model's length, and of the
  diameter its waterplane stiffness gives (rho g pi D^2 / 4), hung at p^L below the hook;
- the envelope is the predicted most probable maximum excursion (``~/response``): an
  ellipse around the hook with the hook's swing, x and y (``hook_x``, ``hook_y``), and
  one around the load's lowest point with the swing plus the tilt over the length below
  the hook (``load_tilt_y`` moves it along x, ``load_tilt_x`` along y). The maxima are
  added, which no single wave group gives: an upper bound, as a margin should be.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

from fc_monitor.assessment import Level
from fc_monitor.model import CraneModel
from fc_monitor.palette import LEVEL_COLOURS, rgb, SEA_COLOUR
from fc_monitor.response import RESPONSE_NAMES
from fc_monitor.view.channels import FRAME

#: points of an envelope's ellipse
ELLIPSE_POINTS = 24
#: colours (r, g, b, alpha) of the parts that do not change with the level
HULL_COLOUR = (0.45, 0.47, 0.50, 1.0)
CRANE_COLOUR = (0.95, 0.65, 0.10, 1.0)
WIRE_COLOUR = (0.10, 0.10, 0.10, 1.0)
LOAD_COLOUR = (0.35, 0.38, 0.42, 1.0)
WATER_COLOUR = rgb(SEA_COLOUR) + (0.25,)
_IDENTITY = {'x': 0.0, 'y': 0.0, 'z': 0.0, 'w': 1.0}


@dataclass(frozen=True)
class Hull:
    """The barge as drawn: a box [m], and where still water is in the barge frame."""

    length_m: float
    breadth_m: float
    draught_m: float
    freeboard_m: float
    water_z_m: float            # z of still water relative to CG^C (negative: CG above it)


@dataclass(frozen=True)
class Envelope:
    """Semi-axes [m] of the predicted excursion, along the barge's x and y."""

    hook_x_m: float
    hook_y_m: float
    bottom_x_m: float           # the load's lowest point
    bottom_y_m: float


def hull_of(model: CraneModel) -> Hull:
    """Return the box drawn for the barge of ``model`` (see the module's note)."""
    rho_g = model.water_density_kg_m3 * model.gravity_m_s2
    c = model.barge_stiffness_matrix
    area = c[2, 2] / rho_g
    water_z = -model.cg_height_above_water_m
    if area > 0.0 and c[3, 3] > 0.0 and c[4, 4] > 0.0:
        ratio = math.sqrt(c[4, 4] / c[3, 3])
        length, breadth = math.sqrt(area * ratio), math.sqrt(area / ratio)
        draught = model.barge_mass_matrix[0, 0] / (model.water_density_kg_m3 * area)
    else:                       # a model without hydrostatics: a box around the crane
        length = 2.0 * (abs(float(model.slew_axis_m[0])) + model.tip_radius_m)
        breadth, draught = length / 2.5, 2.0
    return Hull(length, breadth, draught, draught, water_z)


def load_diameter_m(model: CraneModel) -> float:
    """Return the load's diameter from its waterplane stiffness, rho g pi D^2 / 4 [m]."""
    rho_g = model.water_density_kg_m3 * model.gravity_m_s2
    area = model.load_heave_stiffness_n_m / rho_g
    return math.sqrt(4.0 * area / math.pi) if area > 0.0 else 1.0


def envelope_of(rows: Sequence[Tuple[float, float, float, float]],
                hook_to_bottom_m: float) -> Envelope:
    """
    Return the envelope of a prediction: ``rows`` of ``~/response`` (std, mpm, limit, u).

    ``hook_to_bottom_m``: the length of load below the hook [m].
    """
    mpm = {name: row[1] for name, row in zip(RESPONSE_NAMES, rows)}
    hook_x, hook_y = abs(mpm['hook_x']), abs(mpm['hook_y'])
    tilt_x, tilt_y = (math.radians(abs(mpm[k])) for k in ('load_tilt_x', 'load_tilt_y'))
    return Envelope(hook_x, hook_y, hook_x + hook_to_bottom_m * math.sin(tilt_y),
                    hook_y + hook_to_bottom_m * math.sin(tilt_x))


def _point(x: float, y: float, z: float) -> Dict[str, float]:
    return {'x': float(x), 'y': float(y), 'z': float(z)}


def _pose(x: float, y: float, z: float, yaw_rad: float = 0.0) -> Dict[str, Any]:
    if yaw_rad == 0.0:
        return {'position': _point(x, y, z), 'orientation': dict(_IDENTITY)}
    return {'position': _point(x, y, z), 'orientation': {
        'x': 0.0, 'y': 0.0, 'z': math.sin(yaw_rad / 2.0), 'w': math.cos(yaw_rad / 2.0)}}


def _colour(rgba: Sequence[float]) -> Dict[str, float]:
    return dict(zip('rgba', (float(c) for c in rgba)))


def _ellipse(cx: float, cy: float, z: float, a: float, b: float) -> List[Dict[str, float]]:
    return [_point(cx + a * math.cos(t), cy + b * math.sin(t), z)
            for t in (2.0 * math.pi * k / ELLIPSE_POINTS for k in range(ELLIPSE_POINTS))]


def _entity(entity_id: str, **primitives: List[Dict[str, Any]]) -> Dict[str, Any]:
    return {'frame_id': FRAME, 'id': entity_id, **primitives}


def _line(points: List[Dict[str, float]], thickness_m: float, colour: Sequence[float],
          kind: str = 'LINE_STRIP') -> Dict[str, Any]:
    return {'type': kind, 'pose': _pose(0.0, 0.0, 0.0), 'thickness': thickness_m,
            'scale_invariant': False, 'points': points, 'color': _colour(colour)}


def static_entities(model: CraneModel, hull: Hull) -> List[Dict[str, Any]]:
    """Return the entities no configuration moves: the sea's surface and the hull."""
    hull_height = hull.draught_m + hull.freeboard_m
    water_size = 3.0 * max(hull.length_m, model.load_length_m)
    return [
        _entity('water', cubes=[{'pose': _pose(0.0, 0.0, hull.water_z_m),
                                 'size': _point(water_size, water_size, 0.05),
                                 'color': _colour(WATER_COLOUR)}]),
        _entity('barge', cubes=[{
            'pose': _pose(0.0, 0.0, hull.water_z_m - hull.draught_m + hull_height / 2.0),
            'size': _point(hull.length_m, hull.breadth_m, hull_height),
            'color': _colour(HULL_COLOUR)}]),
    ]


def scene_record(model: CraneModel, hull: Hull, slew_deg: float, wire_length_m: Optional[float],
                 level: Level = Level.OK,
                 rows: Optional[Sequence[Tuple[float, float, float, float]]] = None,
                 heading_deg: Optional[float] = None,
                 static: Optional[List[Dict[str, Any]]] = None) -> Optional[Dict[str, Any]]:
    """
    Return the ``/scene`` record (``foxglove.SceneUpdate`` fields) of a configuration.

    Parameters
    ----------
    model : CraneModel
        Barge, crane and load.
    hull : Hull
        From :func:`hull_of`.
    slew_deg : float
        0 = boom over the bow, 90 = over port.
    wire_length_m : float or None
        Boom tip to hook; None: the model's default.
    level : Level
        The alert's level: the colour of the envelope and of the label.
    rows : sequence of (std, mpm, limit, utilisation), optional
        ``~/response`` of this configuration: the envelope; None: none drawn.
    heading_deg : float, optional
        Waves from, relative to the bow (counter-clockwise): an arrow the way they go.
    static : list of dict, optional
        :func:`static_entities` of the model and hull, made once (the same objects in
        every scene: the SDK's side builds their messages once).

    Returns
    -------
    dict or None
        None for a configuration the model refuses: a wire that is not a positive
        finite length, or that puts the hook under still water (the rule of
        :func:`fc_monitor.model.geometry`, whose P^C and p^W these are).

    """
    wire = model.default_wire_length_m if wire_length_m is None else float(wire_length_m)
    z_tip_above_water = model.cg_height_above_water_m + model.tip_height_m
    if not (math.isfinite(slew_deg) and math.isfinite(wire)) or wire <= 0.0 \
            or wire > z_tip_above_water:
        return None
    s = math.radians(slew_deg)
    x0, y0 = (float(v) for v in model.slew_axis_m)
    tip = (x0 + model.tip_radius_m * math.cos(s), y0 + model.tip_radius_m * math.sin(s),
           model.tip_height_m)
    hook = (tip[0], tip[1], tip[2] - wire)
    offset = model.hook_offset_m
    cg_load = (hook[0] - offset[0], hook[1] - offset[1], hook[2] - offset[2])
    length = model.load_length_m
    diameter = load_diameter_m(model)
    bottom_z = cg_load[2] - length / 2.0
    deck_z = hull.water_z_m + hull.freeboard_m
    level_colour = rgb(LEVEL_COLOURS[Level(level)]) + (1.0,)
    entities = list(static if static is not None else static_entities(model, hull)) + [
        _entity('boom', cubes=[{'pose': _pose(x0, y0, deck_z + 3.0, s),   # the crane house
                                'size': _point(10.0, 8.0, 6.0),
                                'color': _colour(CRANE_COLOUR)}],
                lines=[_line([_point(x0, y0, deck_z + 6.0), _point(*tip)], 1.5,
                             CRANE_COLOUR)]),
        _entity('wire', lines=[_line([_point(*tip), _point(*hook)], 0.25, WIRE_COLOUR)],
                spheres=[{'pose': _pose(*hook), 'size': _point(1.5, 1.5, 1.5),
                          'color': _colour(WIRE_COLOUR)}]),
        _entity('load', cylinders=[{'pose': _pose(*cg_load),
                                    'size': _point(diameter, diameter, length),
                                    'bottom_scale': 1.0, 'top_scale': 1.0,
                                    'color': _colour(LOAD_COLOUR)}]),
        _entity('label', texts=[{
            'pose': _pose(tip[0], tip[1], tip[2] + 8.0), 'billboard': True, 'font_size': 14.0,
            'scale_invariant': True, 'color': _colour(level_colour),
            'text': f'{Level(level).name}: slew {slew_deg:.0f} deg, wire {wire:.1f} m'}]),
    ]
    if rows is not None:
        env = envelope_of(rows, hook[2] - bottom_z)
        entities.append(_entity('hook_envelope', lines=[_line(
            _ellipse(hook[0], hook[1], hook[2], env.hook_x_m, env.hook_y_m), 0.3, level_colour,
            'LINE_LOOP')]))
        entities.append(_entity('load_envelope', lines=[_line(
            _ellipse(hook[0], hook[1], bottom_z, env.bottom_x_m, env.bottom_y_m), 0.3,
            level_colour, 'LINE_LOOP')]))
    if heading_deg is not None and math.isfinite(heading_deg):
        h = math.radians(heading_deg)            # waves come from h: they travel to h + pi
        r = 0.6 * hull.length_m + 20.0
        entities.append(_entity('waves', arrows=[{
            'pose': _pose(r * math.cos(h), r * math.sin(h), hull.water_z_m + 1.0, h + math.pi),
            'shaft_length': 20.0, 'shaft_diameter': 1.5, 'head_length': 6.0,
            'head_diameter': 4.0, 'color': _colour(WATER_COLOUR[:3] + (1.0,))}]))
    return {'deletions': [{'type': 'ALL', 'id': ''}], 'entities': entities}

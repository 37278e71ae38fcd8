"""
What the operator's view sends, and when: a pure state machine, time passed in.

:class:`ViewState` takes the node's messages one at a time (``offer(key, message,
time_ns)``, the keys of the node's outputs and inputs) and returns the frames to send:
(channel key, record, log time). The live view process and the playback of a decision
log (:mod:`fc_monitor.view.process`, :mod:`fc_monitor.view.playback`) both run it, so a
lift replayed from its log shows what the operator saw.

- Every alert and readable spectrum is a frame at once.
- The modes (``/natural_periods``), the prediction (``/utilisation``), the crane
  (``/crane``) and the scene (``/scene``) follow the joint states, which come at up to
  200 Hz, each of them a recompute: they are sent at most every :data:`SCENE_PERIOD_NS`
  of log time (10 Hz, what a person reads). A change in between is kept back and sent,
  the newest of it, at the end of the period by the next input after it, or at its
  own time by :meth:`ViewState.flush` (the live server's idle moments, the end of a
  log). The scene is drawn on what the view knows then, every change counted. A scene frame
  holds what the scene is drawn from; :meth:`ViewState.scene_of` draws it when it is sent.
- :meth:`ViewState.latest` returns the latest frame of every channel, for a client
  that joins: the Foxglove protocol keeps nothing for late joiners.
"""

from typing import Any, Dict, List, NamedTuple, Optional, Tuple

from fc_monitor.assessment import Level
from fc_monitor.model import CraneModel
from fc_monitor.view import records
from fc_monitor.view.channels import SCENE_PERIOD_NS
from fc_monitor.view.scene import hull_of, scene_record, static_entities

#: the utilisation thresholds shown before the first alert says the node's
DEFAULT_WARN_UTILISATION = 0.7
DEFAULT_ERROR_UTILISATION = 1.0


class Frame(NamedTuple):
    """One message of the view: its channel's key, its record, its log time [ns]."""

    channel: str
    record: Dict[str, Any]
    time_ns: int


class ViewState:
    """
    The view's state: the latest configuration, prediction and alert, and each channel's.

    Parameters
    ----------
    model : CraneModel
        The node's model (the scene's geometry).
    slew_joint, hoist_joint : str
        Joint names of slew (rad) and hoist (m), as the node's parameters.

    """

    def __init__(self, model: CraneModel, slew_joint: str = 'slew',
                 hoist_joint: str = 'hoist') -> None:
        self.model = model
        self.hull = hull_of(model)
        self._static = static_entities(model, self.hull)     # the same in every scene
        self.slew_joint = slew_joint
        self.hoist_joint = hoist_joint
        self._latest: Dict[str, Frame] = {}
        self._slew_deg: Optional[float] = None
        self._wire_m: Optional[float] = None
        self._rows: Optional[List[Tuple[float, float, float, float]]] = None
        self._periods: Optional[Dict[str, Any]] = None     # a recompute not sent yet
        self._response_msg: Any = None                     # a prediction not sent yet
        self._level = Level.OK
        self._heading: Tuple[Optional[float], str] = (None, '')
        self._thresholds = (DEFAULT_WARN_UTILISATION, DEFAULT_ERROR_UTILISATION)
        self._hold = False                        # offer(draw=False): keep changes back
        self._drawn_ns: Optional[int] = None      # when the crane and scene were drawn
        self._due_ns: Optional[int] = None        # a change to draw since, or None

    # -- the node's messages in, frames out ----------------------------------------

    def offer(self, key: str, msg: Any, time_ns: int, draw: bool = True) -> List[Frame]:
        """
        Return the frames of one of the node's messages (none for a key not read).

        ``draw`` False: a change of the modes, prediction or crane is only kept for the
        next :meth:`flush` (the live server takes the newest of them 10 times a second).
        """
        self._hold = not draw
        frames = [] if self._hold else self._draw_if_due(time_ns)
        if key == 'resonance_alert':
            frames += self._alert(msg, time_ns)
        elif key == 'natural_frequencies':
            self._periods = records.periods_record(msg)
            frames += self._changed(time_ns)
        elif key == 'response':
            frames += self._response(msg, time_ns)
        elif key == 'joint_states':
            reading = records.crane_reading(msg, self.slew_joint, self.hoist_joint)
            if reading is not None:
                self._slew_deg = reading[0]
                if reading[1] is not None:
                    self._wire_m = reading[1]
                frames += self._changed(time_ns)
        elif key == 'wave_spectrum':
            sea = records.sea_record(msg)
            if sea is not None:
                frames.append(self._frame('sea', sea, time_ns))
        return frames

    def flush(self) -> List[Frame]:
        """Draw a change kept back by the period now, at the time of the latest one."""
        if self._due_ns is None:
            return []
        return self._draw(self._due_ns)

    def latest(self, channel: Optional[str] = None) -> List[Frame]:
        """Return the latest frame of ``channel`` (None: of every channel), oldest first."""
        if channel is not None:
            return [self._latest[channel]] if channel in self._latest else []
        return sorted(self._latest.values(), key=lambda f: f.time_ns)

    # -- internals -------------------------------------------------------------------

    def _frame(self, channel: str, record: Dict[str, Any], time_ns: int) -> Frame:
        frame = Frame(channel, record, int(time_ns))
        self._latest[channel] = frame
        return frame

    def _alert(self, msg: Any, time_ns: int) -> List[Frame]:
        log, status = records.alert_records(msg)
        self._level = records.level_of(msg.level)
        values = status['values']
        warn = records.finite(values.get('warn_utilisation'))
        error = records.finite(values.get('error_utilisation'))
        if warn is not None and error is not None:
            self._thresholds = (warn, error)
        if status['heading_deg'] is not None:
            self._heading = (status['heading_deg'], status['heading_source'])
        frames = [self._frame('alert', log, time_ns), self._frame('alert_status', status, time_ns)]
        return frames + self._changed(time_ns)

    def _response(self, msg: Any, time_ns: int) -> List[Frame]:
        rows = records.response_rows(msg)
        if rows is None:
            return []
        self._rows = rows
        self._response_msg = msg
        return self._changed(time_ns)

    def _changed(self, time_ns: int) -> List[Frame]:
        """Send a change of modes, prediction or crane now, or once the period is out."""
        if not self._hold and (self._drawn_ns is None
                               or time_ns - self._drawn_ns >= SCENE_PERIOD_NS):
            return self._draw(time_ns)
        self._due_ns = time_ns              # the latest change kept back
        return []

    def _draw_if_due(self, time_ns: int) -> List[Frame]:
        """Before ``time_ns`` is taken: draw a kept-back change at the end of its period."""
        if self._due_ns is not None and self._drawn_ns is not None \
                and time_ns - self._drawn_ns >= SCENE_PERIOD_NS:
            return self._draw(self._drawn_ns + SCENE_PERIOD_NS)
        return []

    def _draw(self, time_ns: int) -> List[Frame]:
        self._due_ns = None
        frames = []
        if self._periods is not None:
            frames.append(self._frame('natural_periods', self._periods, time_ns))
            self._periods = None
        if self._response_msg is not None:
            frames.append(self._frame('utilisation', records.utilisation_record(
                self._response_msg, *self._thresholds), time_ns))
            self._response_msg = None
        if frames:
            self._drawn_ns = time_ns
        if self._slew_deg is None:
            return frames                   # no configuration yet: no crane to draw
        self._drawn_ns = time_ns
        heading, source = self._heading
        wire = self.model.default_wire_length_m if self._wire_m is None else self._wire_m
        crane = {'slew_deg': self._slew_deg, 'wire_length_m': wire,
                 'heading_deg': heading, 'heading_source': source}
        # the scene as what it is drawn from (a few numbers, the rows shared with the
        # prediction's): the sender draws it (scene_of), a long log's frames stay small
        scene = {'slew_deg': self._slew_deg, 'wire_length_m': wire, 'level': int(self._level),
                 'rows': self._rows, 'heading_deg': heading}
        return frames + [self._frame('crane', crane, time_ns),
                         self._frame('scene', scene, time_ns)]

    def scene_of(self, spec: Dict[str, Any]) -> Optional[Dict[str, Any]]:
        """Return the ``/scene`` record of a scene frame's record; None if it cannot be drawn."""
        return scene_record(self.model, self.hull, spec['slew_deg'], spec['wire_length_m'],
                            Level(spec['level']), spec['rows'], spec['heading_deg'],
                            self._static)

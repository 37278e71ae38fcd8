"""
The crane in MuJoCo: a model file and a configuration turned into a multibody model.

The generator (:func:`build`) makes three bodies on a kinematic tree:

- the barge, a free body about CG^C with the rigid part of M^C plus a diagonal
  armature on its free joint (:mod:`fc_monitor.verify.masses`);
- the wire, a light rod from the boom tip (a site on the barge) to the hook,
  on a ball joint at the tip: inextensible by construction;
- the load, a body about CG^L with the rigid part of M^L at the equilibrium
  immersion, on a ball joint at the hook.

MuJoCo does the multibody dynamics (mass matrix, Coriolis, joints); the forces
it cannot know are applied every evaluation from the bodies' poses:

- the barge's hydrostatic restoring and mooring, -C^C (x, theta) with theta the
  rotation vector, as a force and a moment about CG^C in earth axes, about the
  loaded equilibrium; plus the static reaction of the crane load, the extra
  buoyancy F (the net tip load) as a vertical force at a point fixed in the
  barge under the boom tip at the waterline (``preload='buoyancy'``, conservative) or
  as the same force and moment fixed in earth axes (``preload='wrench'``);
- the load's weight at CG^L (the model file's own mass, which need not be its
  inertial mass) and its buoyancy rho g A s, s the immersed length along the
  pile's axis from the pose, at the centre of the immersed part;
- the wire's weight at its centre.

The reference pose (barge level, wire and load vertical) is the loaded
equilibrium the linear model assumes; :func:`static_equilibrium` finds it from
the unloaded float. Time integration is a classical Runge-Kutta 4 on the
engine's accelerations (``mj_forward``), forces recomputed at every stage.
"""

from dataclasses import dataclass
from typing import Optional

from fc_monitor.model.configuration import geometry
from fc_monitor.model.modelfile import CraneModel
from fc_monitor.verify import VerificationError
from fc_monitor.verify.masses import fit_rigid_body, RigidFit
import numpy as np

#: The wire's mass as a fraction of the load's own mass (a light rod; it must be > 0).
WIRE_MASS_FRACTION = 1e-6
#: Number of velocities: barge free joint (6), wire ball (3), load ball (3).
NV = 12
PRELOADS = ('buoyancy', 'wrench')


def _import_mujoco():
    try:
        import mujoco
    except ImportError:
        raise VerificationError('fc-monitor verify needs MuJoCo, which is not installed: '
                                'pip install .[verify]') from None
    return mujoco


@dataclass(frozen=True)
class EngineSetup:
    """What the generator put into the MuJoCo model (all SI, earth axes at equilibrium)."""

    slew_deg: float
    wire_length_m: float
    immersion_m: float
    barge_fit: RigidFit
    load_fit: RigidFit
    wire_mass_kg: float
    net_tip_load_n: float          # load weight - buoyancy + wire weight at equilibrium
    preload: str
    preload_point_m: np.ndarray    # (3,) body point of the barge carrying the extra buoyancy
    xml: str


class CraneEngine:
    """
    A MuJoCo model of one crane configuration and the forces it is driven by.

    Built by :func:`build`. ``qpos_eq`` is the loaded equilibrium (barge level,
    wire and load vertical). Tangent coordinates (12): barge translation (earth
    axes), barge rotation (body axes), wire rotation relative to the barge, load
    rotation relative to the wire.
    """

    def __init__(self, mujoco, model: CraneModel, setup: EngineSetup, geo) -> None:
        self.mujoco = mujoco
        self.setup = setup
        self.m = mujoco.MjModel.from_xml_string(setup.xml)
        self.m.dof_armature[0:6] = setup.barge_fit.armature
        self.d = mujoco.MjData(self.m)
        self._barge = self.m.body('barge').id
        self._wire = self.m.body('wire').id
        self._load = self.m.body('load').id
        self._c = np.asarray(model.barge_stiffness_matrix, dtype=float)
        self._g = model.gravity_m_s2
        self._rho_g_a = model.load_heave_stiffness_n_m       # rho g A_WL
        self._length = model.load_length_m
        self._load_weight = model.load_mass_kg * model.gravity_m_s2
        self._wire_weight = setup.wire_mass_kg * model.gravity_m_s2
        self.qpos_eq = self.d.qpos.copy()
        self._pos_eq = self.qpos_eq[0:3].copy()
        self._preload_torque = np.cross(setup.preload_point_m,
                                        [0.0, 0.0, setup.net_tip_load_n])
        self._xfrc = np.zeros((self.m.nbody, 6))

    # -- forces and accelerations ---------------------------------------------------------
    def _forces(self, d=None) -> np.ndarray:
        """xfrc_applied (nbody, 6) [force, torque] at each body's centre of mass, earth axes."""
        d = self.d if d is None else d
        x = self._xfrc
        x[:] = 0.0
        # barge: hydrostatics + mooring about the loaded equilibrium, and the static reaction
        pos = d.xpos[self._barge]
        force, torque = self._barge_wrench(pos, d.xmat[self._barge].reshape(3, 3))
        com = d.xipos[self._barge]
        torque += np.cross(pos - com, force)          # moved from CG^C to the body's com
        x[self._barge, 0:3] = force
        x[self._barge, 3:6] = torque
        # wire: its weight at its centre
        x[self._wire, 2] = -self._wire_weight
        # load: weight at CG^L, buoyancy of the immersed part at its centre
        cg = d.xpos[self._load]
        axis = d.xmat[self._load].reshape(3, 3)[:, 2]
        bottom = cg - 0.5 * self._length * axis
        if axis[2] > 1e-9:
            s = min(max(-bottom[2] / axis[2], 0.0), self._length)
        else:
            s = self._length if bottom[2] < 0.0 else 0.0
        buoy = np.array([0.0, 0.0, self._rho_g_a * s])
        centre = bottom + 0.5 * s * axis
        force = buoy + np.array([0.0, 0.0, -self._load_weight])
        com = d.xipos[self._load]
        torque = np.cross(centre - com, buoy) + np.cross(cg - com, [0.0, 0.0, -self._load_weight])
        x[self._load, 0:3] = force
        x[self._load, 3:6] = torque
        return x

    def _barge_wrench(self, pos: np.ndarray, rot: np.ndarray):
        """Hydrostatic force and moment about CG^C (earth axes) at a barge pose."""
        q6 = np.concatenate((pos - self._pos_eq, _rotation_vector(rot)))
        w = -self._c @ q6
        force = w[0:3].copy()
        torque = w[3:6].copy()
        lift = np.array([0.0, 0.0, self.setup.net_tip_load_n])
        force += lift
        if self.setup.preload == 'buoyancy':
            torque += np.cross(rot @ self.setup.preload_point_m, lift)
        else:
            torque += self._preload_torque
        return force, torque

    def unloaded_float(self, iterations: int = 20) -> np.ndarray:
        """
        Return qpos of the barge floating without the crane load, wire and load hung vertically.

        Newton on the barge's hydrostatic force and moment alone (heave, roll,
        pitch; the free drift coordinates stay).
        """
        from scipy.spatial.transform import Rotation
        x = np.zeros(6)           # barge translation, rotation vector (earth axes)

        def wrench(v):
            f, t = self._barge_wrench(self._pos_eq + v[0:3],
                                      Rotation.from_rotvec(v[3:6]).as_matrix())
            return np.concatenate((f, t))

        for _ in range(iterations):
            w = wrench(x)
            if np.abs(w).max() < 1e-6:
                break
            jac = np.empty((6, 6))
            for j in range(6):
                e = np.zeros(6)
                e[j] = 1e-6
                jac[:, j] = (wrench(x + e) - wrench(x - e)) / 2e-6
            dx, *_ = np.linalg.lstsq(jac, -w, rcond=1e-12)
            x = x + dx
        r_c = Rotation.from_rotvec(x[3:6])
        q = self.qpos_eq.copy()
        q[0:3] += x[0:3]
        q[3:7] = _wxyz(r_c)
        q[7:11] = _wxyz(r_c.inv())
        q[11:15] = [1.0, 0.0, 0.0, 0.0]
        return q

    def acceleration(self, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        """Return qacc (12,) of the engine at (qpos, qvel), forces from that pose."""
        mj, d = self.mujoco, self.d
        d.qpos[:] = qpos
        d.qvel[:] = qvel
        mj.mj_kinematics(self.m, d)
        d.xfrc_applied[:] = self._forces()
        mj.mj_forward(self.m, d)
        return d.qacc.copy()

    def displaced(self, tangent: np.ndarray, qpos: Optional[np.ndarray] = None) -> np.ndarray:
        """Return qpos moved from ``qpos`` (default: equilibrium) by a tangent vector (12,)."""
        out = (self.qpos_eq if qpos is None else qpos).copy()
        self.mujoco.mj_integratePos(self.m, out, np.asarray(tangent, dtype=float), 1.0)
        return out

    def difference(self, qpos: np.ndarray, qpos_ref: Optional[np.ndarray] = None) -> np.ndarray:
        """Return the tangent vector (12,) from ``qpos_ref`` (default: equilibrium) to qpos."""
        out = np.zeros(NV)
        ref = self.qpos_eq if qpos_ref is None else qpos_ref
        self.mujoco.mj_differentiatePos(self.m, out, 1.0, ref, qpos)
        return out

    def qpos_from_delta(self, delta: np.ndarray) -> np.ndarray:
        """
        Return the engine's qpos for a displacement of the linear model, exactly (no small angles).

        ``delta`` (12,): barge translation and rotation vector, wire and load
        rotation vectors in earth axes (model.md); the wire twist is ignored.
        """
        from scipy.spatial.transform import Rotation
        r_c = Rotation.from_rotvec(delta[3:6])
        r_w = Rotation.from_rotvec([delta[6], delta[7], 0.0])
        r_l = Rotation.from_rotvec(delta[9:12])
        q = self.qpos_eq.copy()
        q[0:3] += delta[0:3]
        q[3:7] = _wxyz(r_c)
        q[7:11] = _wxyz(r_c.inv() * r_w)
        q[11:15] = _wxyz(r_w.inv() * r_l)
        return q

    def mass_matrix(self) -> np.ndarray:
        """Return the engine's joint-space mass matrix (12, 12) at equilibrium."""
        mj = self.mujoco
        self.acceleration(self.qpos_eq, np.zeros(NV))
        out = np.zeros((NV, NV))
        mj.mj_fullM(self.m, self.d, out)
        return out

    # -- linearization -------------------------------------------------------------------
    def stiffness(self, qpos: Optional[np.ndarray] = None, step: float = 1e-6) -> np.ndarray:
        """
        Return -d qacc / d q (12, 12) at ``qpos`` (default equilibrium), zero velocity.

        Central finite differences of mj_forward accelerations along each tangent
        direction, step ``step`` (m or rad); the forces are recomputed at each pose.
        """
        base = self.qpos_eq if qpos is None else qpos
        zero = np.zeros(NV)
        out = np.empty((NV, NV))
        for j in range(NV):
            e = np.zeros(NV)
            e[j] = step
            plus = self.acceleration(self.displaced(e, base), zero)
            minus = self.acceleration(self.displaced(-e, base), zero)
            out[:, j] = -(plus - minus) / (2.0 * step)
        return out

    def transition_frequencies(self, dt_s: float, eps: float = 1e-6) -> np.ndarray:
        """
        Frequencies (rad/s, ascending, zero modes included) from MuJoCo's own mjd_transitionFD.

        The forces are computed in a control callback (inside every mj_forward
        that MuJoCo's RK4 step and its finite differences make); the discrete
        transition matrix A of one step dt_s has eigenvalues exp(+-i omega dt_s).
        """
        mj = self.mujoco
        self.m.opt.integrator = mj.mjtIntegrator.mjINT_EULER
        self.m.opt.timestep = dt_s
        d = self.d
        d.qpos[:] = self.qpos_eq
        d.qvel[:] = 0.0

        def control(m, data):
            data.xfrc_applied[:] = self._forces(data)

        mj.set_mjcb_control(control)
        try:
            a = np.zeros((2 * NV, 2 * NV))
            mj.mjd_transitionFD(self.m, d, eps, True, a, None, None, None)
        finally:
            mj.set_mjcb_control(None)
        mu = np.linalg.eigvals(a)
        omega = np.abs(np.angle(mu)) / dt_s
        return np.sort(omega)[::2]

    # -- time integration ----------------------------------------------------------------
    def simulate(self, qpos0: np.ndarray, duration_s: float, dt_s: float,
                 qvel0: Optional[np.ndarray] = None) -> np.ndarray:
        """
        Integrate from rest (or ``qvel0``) with RK4; return tangent offsets from equilibrium.

        Shape (n + 1, 12): row k is the state at t = k dt_s, n = round(duration_s / dt_s).
        """
        n = int(round(duration_s / dt_s))
        q = np.array(qpos0, dtype=float)
        v = np.zeros(NV) if qvel0 is None else np.array(qvel0, dtype=float)
        out = np.empty((n + 1, NV))
        out[0] = self.difference(q)
        h = dt_s
        for k in range(n):
            a1 = self.acceleration(q, v)
            v1 = v
            q2 = self.displaced(0.5 * h * v1, q)
            v2 = v + 0.5 * h * a1
            a2 = self.acceleration(q2, v2)
            q3 = self.displaced(0.5 * h * v2, q)
            v3 = v + 0.5 * h * a2
            a3 = self.acceleration(q3, v3)
            q4 = self.displaced(h * v3, q)
            v4 = v + h * a3
            a4 = self.acceleration(q4, v4)
            q = self.displaced(h / 6.0 * (v1 + 2.0 * v2 + 2.0 * v3 + v4), q)
            v = v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            out[k + 1] = self.difference(q)
        return out


def build(model: CraneModel, slew_deg: float, wire_length_m: Optional[float] = None,
          wire_mass_fraction: float = WIRE_MASS_FRACTION,
          preload: str = 'buoyancy') -> CraneEngine:
    """
    Generate the MuJoCo model of one crane configuration.

    Parameters
    ----------
    model : CraneModel
        Barge, crane and load (a model file).
    slew_deg : float
        Slew angle, degrees.
    wire_length_m : float or None
        Wire length, m; None = the model's default.
    wire_mass_fraction : float
        The wire's mass over the load's own mass (> 0; the linear model's wire is massless).
    preload : {'buoyancy', 'wrench'}
        How the barge carries the static crane load (module docstring).

    Raises
    ------
    VerificationError
        A model the generator cannot represent (fixed buoyancy or centre of
        buoyancy or immersion overrides, a hook off the pile's axis), or MuJoCo
        missing.
    ConfigurationError
        A configuration the linear model refuses as well.

    """
    mujoco = _import_mujoco()
    if preload not in PRELOADS:
        raise VerificationError(f'preload {preload!r} is not one of {PRELOADS}')
    if not wire_mass_fraction > 0.0:
        raise VerificationError(f'wire mass fraction {wire_mass_fraction!r} is not positive; '
                                f'a MuJoCo body needs a mass')
    where = model.source
    for value, key in ((model.buoyancy_override_n, 'load buoyancy override'),
                       (model.centre_of_buoyancy_override_m, 'load centre of buoyancy override'),
                       (model.immersion_override_m, 'load immersion override')):
        if value is not None:
            raise VerificationError(
                f'{where}: the model gives a fixed {key}; the engine computes the buoyancy '
                f"from the pile's immersed length and cannot hold a fixed one")
    if np.abs(model.hook_offset_m[0:2]).max() > 1e-9 or model.hook_offset_m[2] <= 0.0:
        raise VerificationError(
            f'{where}: load.hook_offset_m {model.hook_offset_m.tolist()} is not on the '
            f"pile's axis above its centre of gravity (0, 0, z > 0), as the engine's "
            f'hanging pile needs')
    geo = geometry(model, slew_deg, wire_length_m)
    barge_fit = fit_rigid_body(model.barge_mass_matrix, armature=True)
    load_fit = fit_rigid_body(geo.load_mass_matrix[0], armature=False)
    p_c = geo.p_C[0]
    wire = float(geo.wire_length_m[0])
    p_l = geo.p_L[0]
    g = model.gravity_m_s2
    wire_mass = wire_mass_fraction * model.load_mass_kg
    net = float(-(geo.G_L[0, 2] + geo.F_LB0[0, 2])) + wire_mass * g
    preload_point = np.array([p_c[0], p_c[1], -model.cg_height_above_water_m])
    rod = wire_mass * wire ** 2 / 12.0
    xml = f"""<mujoco model="fc_monitor crane">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option gravity="0 0 0" timestep="0.01"/>
  <worldbody>
    <body name="barge" pos="0 0 {model.cg_height_above_water_m!r}">
      <freejoint name="barge"/>
      {_inertial(barge_fit)}
      <site name="boom_tip" pos="{_v(p_c)}"/>
      <site name="extra_buoyancy" pos="{_v(preload_point)}"/>
      <body name="wire" pos="{_v(p_c)}">
        <joint name="wire" type="ball"/>
        <inertial pos="0 0 {-wire / 2.0!r}" mass="{wire_mass!r}"
                  diaginertia="{rod!r} {rod!r} {rod * 1e-2!r}"/>
        <body name="load" pos="{_v(np.array([0.0, 0.0, -wire]) - p_l)}">
          <joint name="load" type="ball" pos="{_v(p_l)}"/>
          {_inertial(load_fit)}
          <site name="hook" pos="{_v(p_l)}"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
    setup = EngineSetup(slew_deg=float(slew_deg), wire_length_m=wire,
                        immersion_m=float(geo.immersion_m[0]), barge_fit=barge_fit,
                        load_fit=load_fit, wire_mass_kg=wire_mass, net_tip_load_n=net,
                        preload=preload, preload_point_m=preload_point, xml=xml)
    return CraneEngine(mujoco, model, setup, geo)


def _inertial(fit: RigidFit) -> str:
    i = fit.inertia_kg_m2
    full = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
    return (f'<inertial pos="{_v(fit.com_m)}" mass="{fit.mass_kg!r}" '
            f'fullinertia="{" ".join(repr(float(x)) for x in full)}"/>')


def _v(p) -> str:
    return ' '.join(repr(float(x)) for x in p)


def _rotation_vector(rot: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) of a rotation matrix (angle < pi)."""
    cos = np.clip(0.5 * (np.trace(rot) - 1.0), -1.0, 1.0)
    angle = np.arccos(cos)
    vee = 0.5 * np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    if angle < 1e-6:
        return vee * (1.0 + angle ** 2 / 6.0)
    return vee * (angle / np.sin(angle))


def _wxyz(r) -> np.ndarray:
    x, y, z, w = r.as_quat()
    return np.array([w, x, y, z])

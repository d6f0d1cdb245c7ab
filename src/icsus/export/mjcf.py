"""MuJoCo MJCF model of an exact rigid-wheel variant, for an independent multibody cross-check.

The writer turns one exact-kinematics, rigid-wheel icsus model and its parameters into an MJCF
document that MuJoCo simulates with its own multibody dynamics, constraint solver and integrator. The
modelling choices below are the ones that must match the icsus exact model for the two to agree;
``tests/test_mjcf.py`` compares static wheel loads, the eigenvalues at equilibrium (MuJoCo's
finite-difference linearization, ``mjd_transitionFD``) and a traction step.

Modelling choices (each mirrors :mod:`derivation.exact`):

* **Chassis**: one body of mass ``m`` and pitch inertia ``I`` at its centre of mass, with a slide
  joint ``x`` (surge), a slide joint ``y`` (heave) and a hinge ``theta`` about the lateral axis
  (positive front down). The surge is free, so traction accelerates the chassis; its d'Alembert
  force acts at the centre of mass and makes no pitching moment, as in icsus, where the surge is
  not a state.
* **Swingarms**: hinged to the chassis at the pivots ``(xp_i, zp_i)``, length ``l_i``, at the
  reference angle ``alpha_i0 = asin((H + zp_i - rho_i)/l_i)``. icsus's arms are massless; MuJoCo
  needs positive mass, so each arm gets ``ARM_MASS`` at its pivot and ``ARM_INERTIA`` about it
  (relative effect on the heave mass about ``ARM_INERTIA/(m r_i^2)``, 2e-5 on ``sport``).
* **Wheel contacts**: bilateral, like icsus's rigid wheels (which never lift off). Each wheel's
  contact patch is a body on a world slide joint along ``x`` (``front_roll``, ``rear_roll``; mass
  ``ARM_MASS``) and an equality ``connect`` (``front_contact``, ``rear_contact``) holds the axle
  ``rho_i`` straight above it: the contact point lies directly below the axle, as in icsus, for
  any arm angle (a round wheel on flat ground), and the patch slides freely, so the constraint
  carries the vertical wheel load only; the horizontal forces are the prescribed drive and brake
  inputs. The sphere drawn at each axle is visual only (no collisions). The equalities are
  MuJoCo's soft constraints made stiff (``solref`` in direct stiffness/damping form, ``solimp``
  impedance 0.9999): that softness, with the arms' inertia, sets the tolerances of the comparison.
  An equality rather than a unilateral contact, because a frictionless contact at equilibrium sits
  1e-16 to 5e-13 m inside its activation distance: MuJoCo's finite-difference
  linearization (``mjd_transitionFD``) then switches the contact off on one side of every
  perturbation and reports eigenvalues 15-29 % off; the smooth equality has no such switch.
* **Springs**: the spring-dampers see the swingarm angle relative to the chassis (the arm hinge
  angle ``q_i``), ``Ds_1 = d1 q1`` and ``Ds_2 = -d2 q2``; each element is a fixed tendon whose
  length is its compression (interconnection ``-d1 q1 + d2 q2``, front ``-d1 q1``, rear
  ``d2 q2``) with the stiffness, damping and preload of the layout (``springlength = -F0/k``).
  The preloads are icsus's static-equilibrium values.
* **Drive and brake forces**: ``Ft2``, ``Fb1``, ``Fb2`` are actuators at the axle sites with a
  world reference frame, horizontal force plus the couple ``-+rho_i F`` that moves its line of
  action to the contact point. They act on the swingarm, which therefore reacts the wheel torque
  (hub motor, shaft drive or arm-mounted caliper), as icsus's shaft drive does. A chain-drive
  set (icsus.params.drive_of) is refused in one line: the chain pull is not exported.
  The actuator controls are in N.
* **Telescopic fork** (a ``-fork`` model, :mod:`derivation.fork`): the front arm is a body
  ``front_fork`` at the reference axle (``L1`` ahead of the centre of mass, ``rho1`` above the
  ground) on a slide joint ``front_slide`` along the fork axis (``rake`` from the vertical, top
  back), its coordinate the fork compression; the fork spring-damper is a fixed tendon on it
  (``k_fork``, ``c_fork``, preload ``F10``); the slide's constraint forces are the bushings'.
  The brake actuator acts on the fork body, so the brake reaction goes through the fork.
  ``alpha0`` holds the rake for the front.
* **Gravity** ``(0, 0, -g)``; the road is flat (the road inputs are not exported).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any
from xml.sax.saxutils import quoteattr

from ..engine.model import Model
from ..engine.numeric import parameter_vector
from ..engine.statics import equilibrium
from ..errors import ModelError, ParameterError
from ..extras import require
from ..params import STOPS, drive_of

__all__ = [
    "MjcfModel",
    "mjcf_model",
    "ARM_MASS",
    "ARM_INERTIA",
    "FORK_MASS",
    "CONTACT_SOLREF",
    "CONTACT_SOLIMP",
    "JOINTS",
    "FORK_JOINTS",
    "ACTUATORS",
    "INTEGRATORS",
    "mujoco_module",
    "load",
    "check",
]

ARM_MASS = 1e-4
"""kg, each swingarm's mass (at its pivot): MuJoCo's bodies need one; icsus's arms have none."""

ARM_INERTIA = 1e-3
"""kg*m**2, each swingarm's inertia about its pivot."""

FORK_MASS = 1e-2
"""kg, the fork slider's mass (at the axle): icsus's fork legs are massless with a rigid wheel;
MuJoCo's body needs one large enough that the fork damper's ``c_fork/FORK_MASS`` stays within
what its finite-difference linearization resolves (relative effect on the chassis masses about
``FORK_MASS/m``, 5e-5 on ``gsxr1000``); its weight is compensated (``gravcomp``), so the
static loads stay icsus's."""

CONTACT_SOLREF = (-1.0e9, -6.0e4)
"""Wheel-ground equality reference in MuJoCo's direct form (-stiffness 1/s**2, -damping 1/s)."""

CONTACT_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)
"""Wheel-ground equality impedance, constant at MuJoCo's largest value (the least soft)."""

JOINTS = ("x", "y", "theta", "front_pivot", "rear_pivot", "front_roll", "rear_roll")
"""MuJoCo joint names in ``qpos`` order: chassis surge, heave, pitch; arm hinges; contact patches."""

FORK_JOINTS = ("x", "y", "theta", "front_slide", "rear_pivot", "front_roll", "rear_roll")
"""The joints of a telescopic-fork model: the fork's slide (compression along its axis, up) for
the front arm's hinge."""

ACTUATORS = ("Ft2", "Fb1", "Fb2")
"""Actuator names, in MuJoCo's ``ctrl`` order: the icsus inputs of the same names, in N."""

_TIMESTEP = 1e-5  # s: resolves the stiff wheel-ground constraints (sqrt(1e9) = 3.2e4 rad/s)


@dataclass(frozen=True)
class MjcfModel:
    """An MJCF document and the numbers it was built from.

    Attributes
    ----------
    xml : str
        The MJCF document.
    layout : str
        icsus layout name.
    joints : tuple of str
        MuJoCo joint names in ``qpos`` order (:data:`JOINTS`).
    preloads : dict
        Spring preloads used (N), from icsus's static equilibrium.
    static_loads : dict
        icsus's static wheel loads ``R1_static``, ``R2_static`` (N), for comparison.
    alpha0 : tuple of float
        Reference swingarm angles (rad).
    """

    xml: str
    layout: str
    joints: tuple[str, ...]
    preloads: dict[str, float]
    static_loads: dict[str, float]
    alpha0: tuple[float, float]


def _bounded_keys(v: dict[str, float]) -> list[str]:
    """The bounded-suspension values of ``v`` that a linear spring-damper cannot reproduce."""
    out = [n for n in sorted(STOPS) if v.get(n, 0.0) > 0.0]
    for c in ("c", "c1", "c2"):
        # the front rebound coefficient of a fork model is the fork damper's (c_fork)
        compression = v.get("c_fork") if c == "c1" and "c_fork" in v else v.get(c)
        if f"{c}_rebound" in v and v[f"{c}_rebound"] != compression:
            out.append(f"{c}_rebound")
    suffixes = ("", "1", "2")
    out += [f"blowoff{i}" for i in suffixes if v.get(f"blowoff{i}", 1.0) != 1.0]
    out += [f"prog{i}" for i in suffixes if v.get(f"prog{i}", 0.0) != 0.0]
    return out


def _f(x: float) -> str:
    return repr(float(x))


def _vec(*xs: float) -> str:
    return " ".join(_f(x) for x in xs)


INTEGRATORS = ("RK4", "Euler", "implicit", "implicitfast")
"""MuJoCo integrators the writer accepts (``mjd_transitionFD`` does not support RK4)."""


def mjcf_model(
    model: Model,
    params: Mapping[str, float],
    *,
    timestep: float = _TIMESTEP,
    integrator: str = "implicit",
) -> MjcfModel:
    """The MJCF model of an exact rigid-wheel icsus model (see the module docstring).

    Parameters
    ----------
    model : Model
        An icsus model with exact kinematics and rigid wheels.
    params : mapping
        Its parameters in SI units.
    timestep : float
        MuJoCo's integration time step in s (default 1e-5).
    integrator : str
        One of :data:`INTEGRATORS` (default ``implicit``: the spring dampers act on the
        near-massless arms, which explicit integrators resolve only with far smaller steps).

    Returns
    -------
    MjcfModel

    Raises
    ------
    ModelError
        ``model`` is not an exact rigid-wheel model.
    ParameterError, EquilibriumError
        Bad parameters, or no static equilibrium.
    """
    p, v = _export_values(model, params, timestep, integrator)
    st = equilibrium(model, p).statics
    preloads = {k: float(st[k]) for k in ("F0", "F10", "F20") if k in st}
    alpha0 = []
    arms, patches, connects = [], [], []
    fork = "k_fork" in v  # a telescopic-fork front (derivation/fork.py): a slide joint
    for i, side, sgn in ((1, "front", 1.0), (2, "rear", -1.0)):
        a, arm, patch, connect = _fork(v) if fork and side == "front" else _arm(v, i, side, sgn)
        alpha0.append(a)
        arms.append(arm)
        patches.append(patch)
        connects.append(connect)
    layout = model.name
    xml = _document(
        layout,
        v,
        timestep,
        integrator,
        arms=arms,
        patches=patches,
        connects=connects,
        tendons=_tendons(v, preloads, fork),
        actuators=_actuators(v),
    )
    return MjcfModel(
        xml=xml,
        layout=layout,
        joints=FORK_JOINTS if fork else JOINTS,
        preloads=preloads,
        static_loads={"R1_static": float(st["R1_static"]), "R2_static": float(st["R2_static"])},
        alpha0=(alpha0[0], alpha0[1]),
    )


def _export_values(
    model: Model, params: Mapping[str, float], timestep: float, integrator: str
) -> tuple[Any, dict[str, float]]:
    """The parameter vector and the values by name, checked exportable (:func:`mjcf_model`)."""
    if model.kinematics != "exact" or model.wheels != "rigid":
        raise ModelError(
            f"the MJCF export needs an exact rigid-wheel model, not {model.name!r} with "
            f"{model.kinematics} kinematics and {model.wheels} wheels"
        )
    if not (isinstance(timestep, (int, float)) and math.isfinite(timestep) and timestep > 0):
        raise ModelError(f"timestep must be a positive number of seconds, got {timestep!r}")
    if integrator not in INTEGRATORS:
        raise ModelError(f"unknown integrator {integrator!r}; choose from {', '.join(INTEGRATORS)}")
    p = parameter_vector(model, params)
    v = dict(zip(model.parameter_names, (float(x) for x in p), strict=True))
    if drive_of(v) == "chain":
        raise ParameterError(
            "the MJCF export has the shaft drive only (the wheel torque reacted by the swingarm), "
            "not this set's chain (xs2, zs2, rs1); give --drive shaft or a shaft-drive set"
        )
    bounded = _bounded_keys(v)
    if bounded:
        raise ParameterError(
            "the MJCF export has linear spring-dampers only: the end stops, asymmetric and "
            f"blow-off dampers and progressive springs are not exported ({', '.join(bounded)}); "
            "use a set without them (icsus.params.linear_idealization)"
        )
    return p, v


def _fork(v: Mapping[str, float]) -> tuple[float, str, str, str]:
    """The telescopic fork's reference angle (its rake), its body, its contact patch's body and
    their contact constraint, as MJCF."""
    e, rho = v["rake"], v["rho1"]
    pos = (v["L1"], 0.0, rho - v["H"])  # the reference axle in the chassis frame
    arm = (
        f'      <body name="front_fork" pos="{_vec(*pos)}" gravcomp="1">\n'
        '        <joint name="front_slide" type="slide" '
        f'axis="{_vec(-math.sin(e), 0.0, math.cos(e))}"/>\n'
        f'        <inertial pos="0 0 0" mass="{_f(FORK_MASS)}" '
        f'diaginertia="{_vec(ARM_INERTIA, ARM_INERTIA, ARM_INERTIA)}"/>\n'
        f'        <geom name="front_wheel" type="sphere" size="{_f(rho)}" '
        'pos="0 0 0" mass="0" contype="0" conaffinity="0"/>\n'
        '        <site name="front_axle" pos="0 0 0"/>\n'
        "      </body>"
    )
    patch = (
        f'    <body name="front_patch" pos="{_vec(pos[0], 0.0, 0.0)}">\n'
        '      <joint name="front_roll" type="slide" axis="1 0 0"/>\n'
        f'      <inertial pos="0 0 0" mass="{_f(ARM_MASS)}" '
        f'diaginertia="{_vec(ARM_INERTIA, ARM_INERTIA, ARM_INERTIA)}"/>\n'
        "    </body>"
    )
    connect = (
        '    <connect name="front_contact" body1="front_fork" body2="front_patch" anchor="0 0 0"/>'
    )
    return e, arm, patch, connect


def _arm(v: Mapping[str, float], i: int, side: str, sgn: float) -> tuple[float, str, str, str]:
    """Swingarm ``i``'s angle at the reference, its body, its contact patch's body and their
    contact constraint, as MJCF."""
    xp, zp, l, rho = v[f"xp{i}"], v[f"zp{i}"], v[f"l{i}"], v[f"rho{i}"]
    s = (v["H"] + zp - rho) / l
    if not -1.0 < s < 1.0:
        raise ModelError(f"the {side} swingarm (l{i} = {l:g} m) cannot reach its wheel")
    a = math.asin(s)
    axle = (sgn * l * math.cos(a), 0.0, -l * math.sin(a))
    arm = (
        f'      <body name="{side}_arm" pos="{_vec(xp, 0.0, zp)}">\n'
        f'        <joint name="{side}_pivot" type="hinge" axis="0 1 0"/>\n'
        f'        <inertial pos="0 0 0" mass="{_f(ARM_MASS)}" '
        f'diaginertia="{_vec(ARM_INERTIA, ARM_INERTIA, ARM_INERTIA)}"/>\n'
        f'        <geom name="{side}_wheel" type="sphere" size="{_f(rho)}" '
        f'pos="{_vec(*axle)}" mass="0" contype="0" conaffinity="0"/>\n'
        f'        <site name="{side}_axle" pos="{_vec(*axle)}"/>\n'
        "      </body>"
    )
    x_axle = xp + axle[0]
    patch = (
        f'    <body name="{side}_patch" pos="{_vec(x_axle, 0.0, 0.0)}">\n'
        f'      <joint name="{side}_roll" type="slide" axis="1 0 0"/>\n'
        f'      <inertial pos="0 0 0" mass="{_f(ARM_MASS)}" '
        f'diaginertia="{_vec(ARM_INERTIA, ARM_INERTIA, ARM_INERTIA)}"/>\n'
        "    </body>"
    )
    connect = (
        f'    <connect name="{side}_contact" body1="{side}_arm" body2="{side}_patch" '
        f'anchor="{_vec(*axle)}"/>'
    )
    return a, arm, patch, connect


def _tendons(v: Mapping[str, float], preloads: Mapping[str, float], fork: bool) -> list[str]:
    """The spring-dampers as MJCF fixed tendons on the arm (or slide) joints, preloaded."""
    tendons = []
    if "k" in v:  # interconnection: compression -d1 q1 + d2 q2
        k, c = v["k"], v["c"]
        f0 = preloads.get("F0", 0.0)
        if f0 != 0.0 and k == 0.0:
            raise ModelError("the interconnection spring has a preload but no stiffness (k = 0)")
        tendons.append(("interconnection", ((-v["d1"], "front"), (v["d2"], "rear")), k, c, f0))
    if fork:  # the fork spring-damper on the slide (its compression)
        tendons.append(("fork", ((1.0, "front_slide"),), v["k_fork"], v["c_fork"], preloads["F10"]))
        tendons.append(("rear_spring", ((v["d2"], "rear"),), v["k2"], v["c2"], preloads["F20"]))
    elif "k1" in v:
        tendons.append(("front_spring", ((-v["d1"], "front"),), v["k1"], v["c1"], preloads["F10"]))
        tendons.append(("rear_spring", ((v["d2"], "rear"),), v["k2"], v["c2"], preloads["F20"]))
    tendon_xml = []
    for name, coefs, k, c, f0 in tendons:
        if f0 != 0.0 and k == 0.0:
            raise ModelError(f"the {name} has a preload but no stiffness")
        length = -f0 / k if k else 0.0
        joints = "".join(
            f'\n      <joint joint="{side if side.endswith("_slide") else side + "_pivot"}" '
            f'coef="{_f(coef)}"/>'
            for coef, side in coefs
        )
        tendon_xml.append(
            f'    <fixed name="{name}" stiffness="{_f(k)}" damping="{_f(c)}" '
            f'springlength="{_f(length)}">{joints}\n    </fixed>'
        )
    return tendon_xml


def _actuators(v: Mapping[str, float]) -> list[str]:
    """The traction and brake forces as MJCF actuators at the axles, in :data:`ACTUATORS` order."""
    rho1, rho2 = v["rho1"], v["rho2"]
    actuators = {
        "Ft2": ("rear_axle", (1.0, 0.0, 0.0, 0.0, -rho2, 0.0)),
        "Fb1": ("front_axle", (-1.0, 0.0, 0.0, 0.0, rho1, 0.0)),
        "Fb2": ("rear_axle", (-1.0, 0.0, 0.0, 0.0, rho2, 0.0)),
    }
    return [
        f'    <general name="{n}" site="{site}" refsite="ground_frame" gear="{_vec(*gear)}"/>'
        for n, (site, gear) in ((n, actuators[n]) for n in ACTUATORS)
    ]


def _document(
    layout: str,
    v: Mapping[str, float],
    timestep: float,
    integrator: str,
    *,
    arms: list[str],
    patches: list[str],
    connects: list[str],
    tendons: list[str],
    actuators: list[str],
) -> str:
    """The MJCF document of the chassis and its parts."""
    title = quoteattr(f"icsus {layout} (exact kinematics, rigid wheels)")
    return f"""<mujoco model={title}>
  <!-- Written by icsus.mjcf from the icsus model and its parameters; see its docstring for the
       modelling choices that must match icsus (bilateral contact below the axle, arms react
       the wheel torque, near-massless arms, springs on the arm angle relative to the chassis). -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{_f(timestep)}" gravity="{_vec(0.0, 0.0, -v["g"])}" integrator="{integrator}"/>
  <default>
    <equality solref="{_vec(*CONTACT_SOLREF)}" solimp="{_vec(*CONTACT_SOLIMP)}"/>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="50 5 0.1" contype="0" conaffinity="0"/>
    <site name="ground_frame" pos="0 0 0"/>
    <body name="chassis" pos="{_vec(0.0, 0.0, v["H"])}">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="y" type="slide" axis="0 0 1"/>
      <joint name="theta" type="hinge" axis="0 1 0"/>
      <inertial pos="0 0 0" mass="{_f(v["m"])}" diaginertia="{_vec(v["I"], v["I"], v["I"])}"/>
{chr(10).join(arms)}
    </body>
{chr(10).join(patches)}
  </worldbody>
  <equality>
{chr(10).join(connects)}
  </equality>
  <tendon>
{chr(10).join(tendons)}
  </tendon>
  <actuator>
{chr(10).join(actuators)}
  </actuator>
</mujoco>
"""


def _warn_on_stderr(message: str) -> None:
    print(f"MuJoCo warning: {' '.join(str(message).split())}", file=sys.stderr, flush=True)


def mujoco_module():
    """MuJoCo, imported and set to report its warnings on stderr, never in a log file.

    MuJoCo's default handler appends every warning (an unstable simulation, a bad ``qpos``) to
    ``MUJOCO_LOG.TXT`` in the current working directory, a stray file in the user's folder. From
    here on, in this process, each warning is one ``MuJoCo warning: ...`` line on stderr instead
    (``mujoco.set_mju_user_warning``), and with MuJoCo 4's log configuration
    (``mujoco.MjLogConfig``) the default handler writes no file for any level; MuJoCo's errors
    stay Python exceptions. Use it instead of ``import mujoco`` wherever icsus runs MuJoCo.

    Raises
    ------
    MissingExtraError
        mujoco is not installed (``pip install 'icsus[mujoco]'``).
    """
    mujoco = require("mujoco", "the MuJoCo check of icsus export mjcf")
    mujoco.set_mju_user_warning(_warn_on_stderr)
    if hasattr(mujoco, "MjLogConfig"):  # MuJoCo >= 4
        cfg = mujoco.MjLogConfig.get()
        if cfg.logto_file:
            cfg.logto_file = False
            cfg.set()
    return mujoco


def load(doc: MjcfModel | str):
    """``(MjModel, MjData)`` of an MJCF document, by :func:`mujoco_module`.

    Raises
    ------
    MissingExtraError
        mujoco is not installed.
    ModelError
        MuJoCo rejects the document (its first message line).
    """
    mujoco = mujoco_module()
    xml = doc.xml if isinstance(doc, MjcfModel) else str(doc)
    try:
        M = mujoco.MjModel.from_xml_string(xml)
    except ValueError as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "no message"
        raise ModelError(f"MuJoCo rejects the MJCF document: {first}") from None
    return M, mujoco.MjData(M)


def check(doc: MjcfModel) -> str:
    """Load ``doc`` in MuJoCo and evaluate it once at its reference state; what was checked.

    Returns
    -------
    str
        E.g. ``"loads in MuJoCo 4.0.0 (nq 5, nv 5, 2 equalities, finite at rest)"``.

    Raises
    ------
    MissingExtraError
        mujoco is not installed.
    ModelError
        MuJoCo rejects the document, or its accelerations at rest are not finite.
    """
    import numpy as np

    mujoco = mujoco_module()
    M, D = load(doc)
    mujoco.mj_forward(M, D)
    if not np.isfinite(D.qacc).all():
        raise ModelError("MuJoCo evaluates the MJCF document to non-finite accelerations at rest")
    return f"loads in MuJoCo {mujoco.__version__} (nq {M.nq}, nv {M.nv}, {M.neq} equalities, finite at rest)"

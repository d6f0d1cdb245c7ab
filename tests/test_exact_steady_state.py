"""Exact kinematics at steady traction: the whole-body moment balance holds in the deformed geometry.

The steady load transfer of the exact models is not Ft2*H/(L1+L2): the chassis has heaved and
pitched, so the contacts and the centre of mass have moved. Here the deformed geometry is rebuilt by
independent code (:mod:`icsus.plot.sideview`, which places the pivots on the rotated chassis and the axles
on circles of radius l_i) and the moments of the contact forces about the centre of mass must vanish:
x1*(R1 - m1*g) + x2*(R2 - m2*g) + (H + y)*Ft2 - sum_i m_i*a*(H + y - rho_i - z_i) = 0 (contacts
at x_i, ground H + y below the centre of mass, unsprung weights at the axles, and with tyred
wheels the unsprung masses' d'Alembert forces -m_i*a of the machine's acceleration
a = Ft2/(m + m1 + m2) at the axle heights rho_i + z_i; m_i = 0 for rigid wheels).
"""

from __future__ import annotations

import numpy as np
import pytest

import icsus
from icsus.engine.simulate import simulate
from icsus.inputs.maneuvers import maneuver
from icsus.params import builtin
from icsus.plot import sideview as sv

FT2 = 1360.0


@pytest.mark.parametrize("wheels", ["rigid", "tyred"])
@pytest.mark.parametrize("name", ["conventional", "hybrid"])
def test_moment_balance_in_the_deformed_geometry(name, wheels):
    ps = builtin("sport")
    m = icsus.model(name, kinematics="exact", wheels=wheels)
    r = simulate(
        m,
        ps,
        maneuver("traction-step", Ft2=FT2),
        duration=15.0,
        n_samples=301,
        rtol=1e-10,
        atol=1e-12,
    )
    y, th = r.y[-1], r.theta[-1]

    def state(n):
        return r[n][-1]

    assert abs(state("ydot")) < 1e-8 and abs(state("thetadot")) < 1e-8  # settled
    z = (0.0, 0.0)
    if wheels == "tyred":  # the axles sit lower by the tyre deflection
        z = (state("z1"), state("z2"))
    pose = sv.pose(sv.Geometry.from_params(ps), y, th, *z)
    x1, x2 = pose.axles[0][0], pose.axles[1][0]
    R1, R2 = r.R1[-1], r.R2[-1]
    # the unsprung weights (tyred) act at the axles, straight above the contacts
    w1, w2 = (ps["m1"] * ps["g"], ps["m2"] * ps["g"]) if wheels == "tyred" else (0.0, 0.0)
    moment = x1 * (R1 - w1) + x2 * (R2 - w2) + (ps["H"] + y) * FT2
    if wheels == "tyred":  # the whole machine accelerates; each wheel's inertia acts at its axle
        a = FT2 / (ps["m"] + ps["m1"] + ps["m2"])
        for i, zi in ((1, z[0]), (2, z[1])):
            moment -= ps[f"m{i}"] * a * (ps["H"] + y - ps[f"rho{i}"] - zi)
    assert abs(moment) < 1e-8 * FT2 * ps["H"]
    weight = (ps["m"] + (ps["m1"] + ps["m2"] if wheels == "tyred" else 0.0)) * ps["g"]
    assert R1 + R2 == pytest.approx(weight, rel=1e-9)
    # and the linear model's closed form is only an approximation here
    linear = FT2 * ps["H"] / (ps["L1"] + ps["L2"])
    assert not np.isclose(r.load_transfer[-1], linear, rtol=1e-3)

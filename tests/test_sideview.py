"""Side-view geometry: wheels stay on the road, swingarm lengths hold, pitch sign is the thesis's."""

from __future__ import annotations

import numpy as np
import pytest

from icsus.errors import IcsusError
from icsus.params import builtin
from icsus.plot import sideview as sv


@pytest.fixture(scope="module")
def geom():
    return sv.Geometry.from_params(builtin("sport"))


@pytest.mark.parametrize(("y", "theta"), [(0.0, 0.0), (-0.03, 0.02), (0.02, -0.04)])
def test_pose_keeps_constraints(geom, y, theta):
    p = sv.pose(geom, y, theta)
    for piv, axle, l, rho in zip(p.pivots, p.axles, (geom.l1, geom.l2), p.radii, strict=True):
        assert np.hypot(*(piv - axle)) == pytest.approx(l, rel=1e-12)
        assert axle[1] == pytest.approx(p.ground + rho, abs=1e-12)


def test_rest_pose_reproduces_thesis_geometry(geom):
    p = sv.pose(geom, 0.0, 0.0)
    ps = builtin("sport")
    assert p.axles[0][0] == pytest.approx(ps["L1"], abs=1e-9)  # front contact L1 ahead of the CoM
    assert p.axles[1][0] == pytest.approx(-ps["L2"], abs=1e-9)


def test_positive_pitch_moves_front_down(geom):
    p0, p1 = sv.pose(geom, 0.0, 0.0), sv.pose(geom, 0.0, 0.05)
    assert p1.pivots[0][1] < p0.pivots[0][1]
    assert p1.pivots[1][1] > p0.pivots[1][1]


def test_unreachable_pose_is_refused(geom):
    with pytest.raises(IcsusError, match="cannot reach"):
        sv.pose(geom, 1.0, 0.0)


def test_figures_are_written(geom, tmp_path):
    t = np.linspace(0, 1, 20)
    assert (
        sv.frame_strip(geom, t, 0.01 * t, 0.01 * t, tmp_path / "s.png", frames=3).stat().st_size
        > 1000
    )
    out = sv.mode_shape_diagram(
        geom, [{"y": 1.0, "theta": 0.0}], ["heave"], tmp_path / "m.png", nodes=[None]
    )
    assert out.stat().st_size > 1000
    assert not list(tmp_path.glob(".*tmp*"))

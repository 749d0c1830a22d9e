"""Every named free-standing robot, and every quadruped shipped with pybullet_data given by
its path, stands in PyBullet for 5 s at the standing pose bodymap picks (a path declares
none: the one :func:`bodymap.standing.find_standing` finds) (``bodymap inspect``'s check:
the run's own rig holding the pose), tilted less than 2 deg, on all its feet."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet_data
import pytest

from bodymap.inspect_robot import inspect_robot
from bodymap.robots import NAMED_ROBOTS, load_imitator
from bodymap.standing import FOUND_SOURCE, choose_standing

DATA = Path(pybullet_data.getDataPath())
FREE_NAMED = [n for n, r in NAMED_ROBOTS.items() if r.floating_base]
#: laikago's own files are y-up (PyBullet's examples turn them with a base orientation); its
#: z-up version is the one that stands upright as given
QUADRUPED_FILES = ["a1/a1.urdf", "aliengo/aliengo.urdf", "laikago/laikago_toes_zup.urdf",
                   "mini_cheetah/mini_cheetah.urdf"]
N_FEET = {"g1": 2}


def _stands(spec: str | Path, n_feet: int) -> None:
    r = inspect_robot(spec, seconds=5.0)
    assert r.floating_base
    im = load_imitator(spec, free_base=True)
    # bodymap's pick: a named robot's own pose; for a path the one a run without a declared
    # pose starts in (found: feet level, CoM over them)
    pick = choose_standing(im.model, im.standing, "", find=im.kind == "urdf").pose
    np.testing.assert_array_equal(list(r.standing.values()), pick)
    if im.kind == "urdf":
        assert r.standing_how.startswith(FOUND_SOURCE)
    assert len(r.feet) == n_feet
    assert all(f.touching for f in r.feet), [f.height for f in r.feet]
    assert r.com_margin is not None and r.com_margin > 0.0
    pb = r.pybullet
    assert pb is not None and pb.error is None
    assert pb.seconds == 5.0 and pb.max_tilt_deg < 2.0
    assert pb.feet_touching == (True,) * n_feet
    assert all(f.touching_pybullet for f in r.feet)
    assert pb.end_height > 0.9 * pb.start_height
    assert pb.stands


@pytest.mark.parametrize("name", FREE_NAMED)
def test_named_robot_stands(name: str) -> None:
    assert {"a1", "g1", "go2"} <= set(FREE_NAMED)
    _stands(name, N_FEET.get(name, 4))


@pytest.mark.parametrize("rel", QUADRUPED_FILES)
def test_pybullet_data_quadruped_stands(rel: str) -> None:
    _stands(DATA / rel, 4)

"""Worlds the imitator acts in.

* :mod:`bodymap.sim.observation`: what a world reports (state, base pose, extras);
* :mod:`bodymap.sim.kinematic`: the kinematic world (no physics; a free base adopted);
* :mod:`bodymap.sim.rig`: a run's PyBullet rig (on its mount or free), the session's world;
* :mod:`bodymap.sim.urdf_file`: the URDF file of a run's model;
* :mod:`bodymap.sim.pybullet_world`: PyBullet physics — gravity, ground contact, position
  motors with effort and velocity limits, kinematic ghosts for the demonstrator.
* :mod:`bodymap.sim.video`: offscreen TinyRenderer video of a PyBullet world (GIF / MP4).

Submodules are imported on use, so ``import bodymap.sim`` stays cheap.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from bodymap.sim.pybullet_world import Ghost, PyBulletWorld, WorldState
    from bodymap.sim.video import VideoRecorder

__all__ = ["Ghost", "PyBulletWorld", "VideoRecorder", "WorldState"]

_LAZY = {
    "Ghost": "bodymap.sim.pybullet_world",
    "PyBulletWorld": "bodymap.sim.pybullet_world",
    "WorldState": "bodymap.sim.pybullet_world",
    "VideoRecorder": "bodymap.sim.video",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'bodymap.sim' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)

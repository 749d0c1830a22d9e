"""Self-collision and ground penetration of a URDF robot (Pinocchio geometry, coal).

* :class:`CollisionModel` (:mod:`bodymap.collision.model`): built once per robot; signed
  distances of the link pairs that can collide (:meth:`CollisionModel.distances`) and the
  lowest point of every link (:meth:`CollisionModel.lowest_points`) for a configuration.
* :mod:`bodymap.collision.geometry`: the URDF's collision shapes, meshes as convex hulls.
* :mod:`bodymap.collision.pairs`: which link pairs can collide (the rule, found once).
"""

from bodymap.collision.model import CollisionModel, LowestPoints, PairDistances
from bodymap.collision.pairs import PairSet

__all__ = ["CollisionModel", "LowestPoints", "PairDistances", "PairSet"]

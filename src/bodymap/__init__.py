"""bodymap: robot imitation across dissimilar bodies.

Correspondence matrices map a demonstrator's degrees of freedom onto an imitator's and
induce state and action metrics (Alissandrakis, Nehaniv and Dautenhahn, 2007); the imitator
minimises them, in a kinematic world or in PyBullet, under joint limits, velocity bounds and
balance.
"""

from bodymap.errors import BodymapError

__version__ = "0.1.0"
__all__ = ["BodymapError", "__version__"]

"""Balance of a free-standing rig: its feet, their phases and the support under the CoM.

:mod:`bodymap.balance.options` holds the options (:class:`BalanceOptions`),
:mod:`bodymap.balance.geometry` the support geometry (polygons, hulls, distances),
:mod:`bodymap.balance.contacts` the feet and their contact points,
:mod:`bodymap.balance.gait` the foot-phase planner (a frozen decision per change of phases)
and :mod:`bodymap.balance.stance` the held feet's drift targets and the CoM's re-entry.
"""

from bodymap.balance.options import BalanceOptions

__all__ = ["BalanceOptions"]

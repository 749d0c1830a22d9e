"""Balance of a free-standing rig: its feet, their phases and the support under the CoM.

:mod:`bodymap.balance.options` holds the options (:class:`BalanceOptions`),
:mod:`bodymap.balance.geometry` the support geometry (polygons, hulls, distances).
"""

from bodymap.balance.options import BalanceOptions

__all__ = ["BalanceOptions"]

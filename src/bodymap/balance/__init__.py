"""Balance of a free-standing rig: its feet, their phases and the support under the CoM.

:mod:`bodymap.balance.options` holds the options (:class:`BalanceOptions`).
"""

from bodymap.balance.options import BalanceOptions

__all__ = ["BalanceOptions"]

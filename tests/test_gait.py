"""The foot-phase planner (bodymap.balance.gait) as a unit: decisions from hand-made
situations of four point feet on the corners of a 0.4 m x 0.3 m rectangle.

The subgoal of these situations is the feet's predicted heights themselves (one imitated DOF
per foot), so that a new subgoal is a new set of heights; the support margins are computed
by the support geometry (SupportPolygon), not by the planner.
"""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.balance.gait import STANCE, SWING, UNLOADING, GaitPlanner
from bodymap.balance.geometry import SupportPolygon
from bodymap.balance.options import BalanceOptions

# foot i stands at PTS[i]; 0-1-2 is a right triangle (right angle at foot 0)
PTS = np.array([[0.2, 0.15, 0.0], [0.2, -0.15, 0.0], [-0.2, 0.15, 0.0], [-0.2, -0.15, 0.0]])
TRIANGLE = SupportPolygon(PTS[:3, :2])
INCENTRE = np.array([0.1, 0.05])  # of the triangle 0-1-2: its inradius is 0.1 m
DOWN = np.zeros(4)


class _Heights:
    """Predicted foot heights: the subgoal itself."""

    track_moves = False
    moved = np.zeros(4)

    def heights(self, subgoal: np.ndarray) -> np.ndarray:
        return np.array(subgoal, dtype=float)


def _planner(**options) -> GaitPlanner:
    p = GaitPlanner(BalanceOptions(**options), np.arange(4), [True] * 4,
                    [np.array([i]) for i in range(4)], np.arange(4))
    d = p.start(np.zeros(4), 0.0, _Heights())
    assert d.phases == (STANCE,) * 4 and d.held == (0, 1, 2, 3) and d.quiet == ()
    return p


def _step(p: GaitPlanner, subgoal, com, lift=None, support=None):
    """One step; ``support`` default: the CoM's distance to the current stance polygon."""
    com = np.asarray(com, dtype=float)
    if support is None:
        poly = SupportPolygon(PTS[list(p.decision.stance), :2])
        support = poly.signed_distance(com)
    lift = np.zeros(4) if lift is None else np.asarray(lift, dtype=float)
    subgoal = np.asarray(subgoal, dtype=float)
    changed = p.advance(subgoal, subgoal, support, com, PTS, lift)
    return changed, (p.decide() if changed else p.decision)


def test_a_foot_wanted_up_is_unloaded_onto_the_other_three_then_released():
    p = _planner()
    up = np.array([0.0, 0.0, 0.0, 0.05])  # foot 3 5 cm up: above lift_height (2 cm)
    changed, d = _step(p, up, (0.0, 0.0))
    assert changed
    assert d.phases == (STANCE, STANCE, STANCE, UNLOADING)
    assert d.held == (0, 1, 2, 3) and d.stance == (0, 1, 2) and d.quiet == (3,)
    assert d.unloading and d.key == ((0, 1, 2, 3), (3,))
    assert d.polygon_rows.tolist() == [0, 1, 2] and d.air_points == ()
    # the CoM is to go unload_depth (0.75) of the way to the triangle's deepest point
    assert TRIANGLE.inradius() == pytest.approx(0.1)
    assert p.com_margin == pytest.approx(0.75 * TRIANGLE.inradius())
    # the CoM at the square's centre is on the triangle's edge: still unloading
    changed, d = _step(p, up, (0.0, 0.0))
    assert not changed and d.phases[3] == UNLOADING
    # once it is deep enough in the triangle, foot 3 is released
    assert TRIANGLE.signed_distance(INCENTRE) == pytest.approx(0.1)
    changed, d = _step(p, up, INCENTRE)
    assert changed and d.phases == (STANCE, STANCE, STANCE, SWING)
    assert d.held == (0, 1, 2) and d.quiet == () and d.air_points == (3,)
    assert not d.unloading and p.com_margin == BalanceOptions().margin
    assert d.held_mask.tolist() == [True, True, True, False]
    assert d.phase_array.tolist() == [STANCE, STANCE, STANCE, SWING]


def _lifted(**options) -> GaitPlanner:
    """Foot 3 up (in the air), the CoM over the triangle of the others."""
    p = _planner(**options)
    up = np.array([0.0, 0.0, 0.0, 0.05])
    _step(p, up, (0.0, 0.0))
    _, d = _step(p, up, INCENTRE)
    assert d.phases[3] == SWING
    _step(p, up, INCENTRE, lift=[0, 0, 0, 0.05])  # (the planner takes in the new phases)
    return p


def test_a_com_outside_the_support_puts_the_feet_in_the_air_down_until_let_down():
    p = _lifted()
    up = np.array([0.0, 0.0, 0.0, 0.05])
    outside = np.array([-0.15, -0.12])  # near foot 3, outside the triangle
    assert TRIANGLE.signed_distance(outside) < -BalanceOptions().margin
    changed, d = _step(p, up, outside, lift=[0, 0, 0, 0.05])
    assert changed and p.landed == [3]  # put down at once (to be held where it lands)
    assert d.phases == (STANCE,) * 4 and d.held == (0, 1, 2, 3)
    # still wanted up, but kept down while the subgoal wants it up
    for _ in range(3):
        changed, d = _step(p, up, (0.0, 0.0))
        assert d.phases == (STANCE,) * 4
    # the subgoal lets it down, then wants it up again: it is unloaded again
    _step(p, DOWN, (0.0, 0.0))
    changed, d = _step(p, up, (0.0, 0.0))
    assert changed and d.phases[3] == UNLOADING


def test_a_foot_let_down_lands_once_on_the_ground_and_its_leg_at_the_subgoal():
    p = _lifted()
    changed, d = _step(p, DOWN, INCENTRE, lift=[0, 0, 0, 0.05])  # let down, still up
    assert d.phases[3] == SWING and not p.landed
    changed, d = _step(p, DOWN, INCENTRE, lift=[0, 0, 0, 0.005])  # within contact_tol
    assert changed and p.landed == [3] and d.phases == (STANCE,) * 4


def test_two_feet_wanted_up_go_together_only_over_a_line_support():
    # FR and RL (feet 1 and 2) wanted up; the CoM on the diagonal 0-3 that is left
    both = np.array([0.0, 0.06, 0.05, 0.0])
    p = _planner()
    _, d = _step(p, both, (0.0, 0.0), support=0.1)
    assert d.phases == (STANCE, UNLOADING, UNLOADING, STANCE)  # a line: margin + line_margin
    assert p.com_margin == BalanceOptions().margin  # (a line's band: the plain margin)
    # without line support only the highest of the two goes (the line has no area)
    p = _planner(line_margin=0.0)
    _, d = _step(p, both, (0.0, 0.0), support=0.1)
    assert d.phases == (STANCE, UNLOADING, STANCE, STANCE)
    # and a CoM far from the line does not make it a support either
    p = _planner()
    _, d = _step(p, both, (0.1, -0.1), support=0.1)
    assert d.phases == (STANCE, UNLOADING, STANCE, STANCE)


def test_feet_no_imitated_dof_moves_are_never_lifted():
    p = GaitPlanner(BalanceOptions(), np.arange(4), [True, True, True, False],
                    [np.array([0]), np.array([1]), np.array([2]), np.zeros(0, dtype=np.intp)],
                    np.arange(4))
    p.start(np.zeros(4), 0.0, _Heights())
    changed, d = _step(p, [0.0, 0.0, 0.0, 0.05], (0.0, 0.0))
    assert not changed and d.phases == (STANCE,) * 4

"""A pushed robot recovers: the a1 standing in PyBullet (QP controller, balance on) is
pushed sideways at its trunk for 0.1 s (PyBullet ``applyExternalForce``) and stays up,
its CoM shifted and brought back over its feet, for pushes up to :data:`PUSH_LIMIT`."""

from __future__ import annotations

import numpy as np
import pytest

from bodymap.balance.options import BalanceOptions
from bodymap.control.options import QPOptions
from bodymap.control.qp_controller import QPController
from bodymap.robots import load_imitator
from bodymap.sim import pybullet_world as pw
from bodymap.sim.rig import PyBulletRig
from bodymap.standing import standing_base

DT = 1.0 / 60.0  # [s]
PUSH_S = 0.1  # [s]
#: The largest push [N] the quasi-static balance holds the a1 (12 kg) up against: an
#: impulse of 12 N s, about 1 m/s of the trunk's speed; at 1.5 times it falls (and so it
#: does with the dynamic model, ``model="zmp"``, measured).
PUSH_LIMIT = 120.0


def _pushed(force: float, model: str, monkeypatch: pytest.MonkeyPatch) -> dict[str, float]:
    im = load_imitator("a1")
    start = im.standing
    base = standing_base(im.model, start)
    rig = PyBulletRig(im.urdf, im.dof_names, fixed_base=False, control_dt=DT, rest_state=start,
                      base_height=float(base[2]))
    ctl = QPController(im.urdf, im.dof_names, QPOptions(gain=0.5),
                       BalanceOptions(enabled=True, lift_feet=False, model=model),
                       floating_base=True)
    ctl.reset(im.dof_names, np.ones(len(start)), dt=DT, start=start, physics=True)
    w = rig.world
    pushing = {"on": False}
    step = pw.p.stepSimulation

    def pushed_step(*args, **kwargs):  # the force holds for every physics step of the push
        if pushing["on"]:
            pos, _ = pw.p.getBasePositionAndOrientation(w.robot_id, physicsClientId=w.client_id)
            pw.p.applyExternalForce(w.robot_id, -1, (0.0, force, 0.0), pos, pw.p.WORLD_FRAME,
                                    physicsClientId=w.client_id)
        return step(*args, **kwargs)

    monkeypatch.setattr(pw.p, "stepSimulation", pushed_step)
    obs = rig.reset(start)
    com_y, tilt, margin = [], [], []
    try:
        for k in range(int(2.0 / DT)):
            pushing["on"] = 0.5 <= k * DT < 0.5 + PUSH_S
            cmd = ctl.command(obs.state, start, np.zeros(len(start)), base=obs.base)
            obs = rig.apply(cmd)
            com_y.append(ctl.info["com_xy"][1])
            margin.append(ctl.info["com_margin"])
            tilt.append(rig.base_tilt())
    finally:
        rig.close()
    return {"max_tilt_deg": float(np.degrees(max(tilt))), "shift_m": float(np.ptp(com_y)),
            "end_margin_m": float(margin[-1]), "end_tilt_deg": float(np.degrees(tilt[-1]))}


@pytest.mark.parametrize("model", ["static", "zmp"])
@pytest.mark.parametrize("force", [60.0, PUSH_LIMIT])
def test_a_pushed_a1_shifts_its_com_and_stands(force, model, monkeypatch):
    r = _pushed(force, model, monkeypatch)
    assert r["shift_m"] > (0.02 if force == PUSH_LIMIT else 0.002)  # the push moved it
    assert r["max_tilt_deg"] < 20.0
    assert r["end_tilt_deg"] < 5.0  # and it stands again
    assert r["end_margin_m"] > 0.05  # its CoM back over its feet


def test_past_the_limit_it_falls(monkeypatch):
    r = _pushed(1.5 * PUSH_LIMIT, "static", monkeypatch)
    assert r["max_tilt_deg"] > 60.0

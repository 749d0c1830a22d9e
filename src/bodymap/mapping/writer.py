"""A :class:`~bodymap.mapping.propose.Proposal` as a map file a person can read and edit.

The file is an ordinary ``bodymap-correspondence/1`` map (:func:`bodymap.retarget.load_map`
reads it) with comments: which robot chain went to which demonstrator limb and why (the
assignment's cost terms), for each weight the two DOFs' similarity, where its sign came from
and its finite-difference check, and every joint left unmapped with the reason.

The ``[[effects]]`` table (EFFECTS.md) is written as a table when the installed map loader
reads it (:func:`effects_supported`), else, or with ``effects_table=False``, commented out
(every line is there, to uncomment).
"""

from __future__ import annotations

import math

from bodymap.mapping.propose import Proposal

__all__ = ["effects_supported", "proposal_toml"]


def effects_supported() -> bool:
    """True if the installed map loader reads an ``[[effects]]`` table."""
    from bodymap.correspondence import FILE_KEYS

    return "effects" in FILE_KEYS


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _side(c) -> str:  # type: ignore[no-untyped-def]
    return {1: "left", -1: "right", 0: "centre"}[c.side]


def _num(v: float) -> str:
    return repr(float(v))


def proposal_toml(p: Proposal, command: str = "", effects_table: bool | None = None) -> str:
    """The proposal as TOML text with comments (module doc).

    Args:
        p: The proposal.
        command: The command line that made it, for the header.
        effects_table: Write ``[[effects]]`` as a table (default: if the loader reads it).
    """
    if effects_table is None:
        effects_table = effects_supported()
    C = p.correspondence
    out: list[str] = []
    add = out.append
    add(f"# {p.demonstrator} -> {p.robot_name}: a map proposed from the robot's URDF by "
        "bodymap (bodymap.mapping.propose).")
    if command:
        add(f"#   {command}")
    add("# Read it, check it (`bodymap map compare`), improve it (`bodymap map search`).")
    add("#")
    add("# Chains (robot -> demonstrator), paired by an assignment on side, place along the body,")
    add("# feet, tree depth, joint count and length (lower cost = closer):")
    for cp in p.chains:
        rc, dc = p.robot_chains[cp.robot], p.demo_chains[cp.demo]
        terms = ", ".join(f"{k} {v:.2f}" for k, v in cp.terms.items() if v)
        add(f"#   {rc.name} ({_side(rc)}{', foot ' + rc.end_frame if rc.foot else ''}, "
            f"{len(rc.dofs)} joints, {rc.length:.2f} m) -> {dc.name} ({_side(dc)}, "
            f"{dc.length:.2f} m): cost {cp.cost:.2f}{' (' + terms + ')' if terms else ''}")
    paired_r = {cp.robot for cp in p.chains}
    paired_d = {cp.demo for cp in p.chains}
    for i, rc in enumerate(p.robot_chains):
        if i not in paired_r:
            add(f"#   {rc.name}: no demonstrator limb (unmapped)")
    left = [dc.name for j, dc in enumerate(p.demo_chains) if j not in paired_d]
    if left:
        add(f"#   demonstrator limbs driving nothing: {', '.join(left)}")
    add("#")
    add("# Weights: each robot joint paired with the demonstrator DOF that moves the limb's")
    add("# landmarks (elbow/knee, wrist/ankle, hand/sole, toe) the same way, at the robot's")
    add("# standing pose and the demonstrator's reference pose (limbs hanging, knees and elbows")
    add("# bent 0.3 rad). sim = similarity of the two motions (1 = the same points the same way);")
    add("# sign from 'direction' (the points move the same way) or 'fold' (a knee or elbow:")
    add("# flexion to flexion); check = finite-difference cosine of the limb end's motion (> 0).")
    add("#")
    add("# Offset: the robot's standing pose (" + p.standing_source + "): the demonstrator at")
    add("# rest lands on it, S_target = S_demo C + offset.")
    if p.unmapped:
        add("#")
        add("# Left unmapped (they hold the standing pose):")
        for j, why in p.unmapped.items():
            add(f"#   {j}: {why}")
    for n in p.notes:
        add(f"# {n}")
    add("")
    add('format = "bodymap-correspondence/1"')
    add(f"name = {_q(C.name)}")
    add(f"demonstrator = {_q(p.demonstrator)}")
    add(f"imitator = {_q(p.robot_name)}")
    add("rows = [")
    out += [f"    {_q(r)}," for r in C.rows]
    add("]")
    add("columns = [")
    out += [f"    {_q(c)}," for c in C.columns]
    add("]")
    by_row: dict[str, list] = {}
    for j in p.joints:
        by_row.setdefault(j.row, []).append(j)
    for row in C.rows:
        if row not in by_row:
            continue
        add("")
        add(f"[weights.{_q(row)}]")
        for j in by_row[row]:
            note = f"; {j.note}" if j.note else ""
            add(f"{_q(j.column)} = {_num(j.weight)}  # sim {j.similarity:.2f}, sign from "
                f"{j.sign_from}, check {j.check:+.2f}{note}")
    if p.offset:
        add("")
        add("[offset]")
        for c in C.columns:
            if c in p.offset:
                add(f"{_q(c)} = {_num(p.offset[c])}")
    if p.kind == "urdf" and p.feet:
        add("")
        add("[robot]")
        add("feet = [" + ", ".join(_q(f) for f in p.feet) + "]  # found: the lowest leaf links")
    if p.effects:
        add("")
        pre = "" if effects_table else "# "
        if not effects_table:
            add("# [[effects]] (EFFECTS.md): each mapped chain's end and the demonstrator point of its")
            add("# limb. Commented out: this bodymap's map loader does not read the table yet.")
        else:
            add("# Effects (EFFECTS.md): each mapped chain's end and the demonstrator point of its limb.")
        for e in p.effects:
            add(f"{pre}[[effects]]")
            add(f"{pre}point = {_q(e.point)}")
            add(f"{pre}frame = {_q(e.frame)}")
            add(f"{pre}weight = {_num(e.weight)}")
            if e.contact is not None:
                add(f"{pre}contact = {_q(e.contact)}  # the leg that steps with this one in a walk")
    text = "\n".join(out) + "\n"
    assert not any(isinstance(v, float) and not math.isfinite(v) for v in p.offset.values())
    return text

"""The quality figures as a printed table (from the plain data of ``quality.json``)."""

from __future__ import annotations

from typing import Any

__all__ = ["quality_table"]


def _num(v: Any, scale: float = 1.0, unit: str = "", digits: int = 3) -> str:
    if v is None:
        return "-"
    return f"{v * scale:.{digits}g}{(' ' + unit) if unit else ''}"


def _pct(v: Any) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def quality_table(q: dict[str, Any]) -> str:
    """Rows ``figure | value`` of a quality record (:meth:`MotionQuality.to_dict`)."""
    rows: list[tuple[str, str]] = []
    sk = q.get("skating")
    if sk:
        rows.append(("stance-foot skating (median / max)",
                     (f"{_num(sk['median_mps'], unit='m/s')} / {_num(sk['max_mps'], unit='m/s')}"
                     f"  ({sk['steps_in_contact']} foot-steps in contact, {sk['contact']})")))
    pe = q["penetration"]
    rows.append(("penetration (max depth / frames)",
                 f"{_num(pe['max_depth_m'], 1000, 'mm')} / {_pct(pe['frames_share'])}"
                 + (f"  (lowest: {pe['lowest_link']})" if pe.get("lowest_link") else "")))
    fl = q.get("floating")
    if fl:
        rows.append(("floating frames", f"{_pct(fl['frames_share'])}  ({fl['rule']})"))
    jl = q["joint_limits"]
    rows.append(("joint limits (max excess / frames)",
                 f"{_num(jl['max_excess'], unit='rad')} / {_pct(jl['frames_share'])}"
                 + (f"  ({jl['worst_joint']})" if jl.get("worst_joint") else "")))
    rows.append(("joint saturation (joint-frames)",
                 f"{_pct(jl['saturation_share'])}  (within {100 * jl['band']:g} % of range)"))
    sc = q.get("self_collision")
    if sc:
        rows.append(("self-collision (frames / max depth)",
                     f"{_pct(sc.get('frames_share'))} / {_num(sc.get('max_depth_m'), 1000, 'mm')}"))
    ji = q["jitter"]
    rows.append(("jitter joints / root pos / root rot",
                 (f"{_num(ji['joints_rad'], unit='rad/step^2')} / "
                 f"{_num(ji['root_position_m'], unit='m/step^2')} / "
                 f"{_num(ji['root_rotation_rad'], unit='rad/step^2')}")))
    ef = q.get("effect_error")
    if ef:
        rows.append(("effect error (mean / max)",
                     f"{_num(ef['mean_m'], unit='m')} / {_num(ef['max_m'], unit='m')}"))
    cm = q.get("com_margin")
    if cm:
        rows.append(("CoM margin (min / median)",
                     f"{_num(cm['min_m'], 1000, 'mm')} / {_num(cm['median_m'], 1000, 'mm')}"
                     + (f"  ({cm['frames_without_support']} frames without support)"
                        if cm["frames_without_support"] else "")))
    st = q.get("steps")
    if st:
        lifts = ", ".join(f"{k} {v}" for k, v in st["lift_offs"].items())
        rows.append(("lift-offs per foot", lifts or "-"))
        if st.get("source_lift_offs") is not None:
            rows.append(("source lift-offs", ", ".join(
                f"{k} {v}" for k, v in st["source_lift_offs"].items()) or "-"))
        rows.append(("root travel (path / net)",
                     (f"{_num(st['root_path_m'], unit='m')} / "
                     f"{_num(st['root_displacement_m'], unit='m')}")))
    width = max(len(a) for a, _ in rows)
    head = f"quality of {q['robot']}: {q['frames']} frames of {q['dt']:.4g} s"
    lines = [head] + [f"  {a:<{width}}  {b}" for a, b in rows]
    lines += [f"  note: {n}" for n in q.get("notes", [])]
    return "\n".join(lines)

"""The replay page: one self-contained HTML file (works offline, opened from disk).

three.js (the vendored build in ``bodymap/data/three/``, its version in :data:`THREE_VERSION`,
MIT licence beside it) and its OrbitControls are inlined as ``data:`` modules of an import
map; the viewer (``bodymap/data/view/viewer.js``) and the scene data (JSON, arrays as
base64 little-endian float32/uint32) are inlined too. The page is a function of the run
only: the same run gives the same bytes.
"""

from __future__ import annotations

import base64
import html
import json
import math
from functools import lru_cache
from importlib import resources
from typing import Any

import numpy as np

from bodymap.view.scene import FOOT_MARK_HEIGHT, Scene

__all__ = ["THREE_VERSION", "render_page", "summary_rows"]

#: The vendored three.js release (``npm pack three@0.170.0``: build/three.module.min.js,
#: examples/jsm/controls/OrbitControls.js, LICENSE).
THREE_VERSION = "0.170.0"

_LABELS = {
    "metric_relative_state": "relative-state metric [rad]",
    "metric_absolute_state": "absolute-state metric [rad]",
    "metric_action": "action metric [rad]",
    "metric_effect": "effect metric [m]",
    "metric_effect_absolute": "absolute effect metric [m]",
    "com_margin": "CoM margin in the support [m]",
    "qp_slack": "QP slack",
}


def _data_text(*parts: str) -> str:
    return resources.files("bodymap").joinpath("data", *parts).read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def _import_map() -> str:
    def module(*parts: str) -> str:
        raw = resources.files("bodymap").joinpath("data", *parts).read_bytes()
        return "data:text/javascript;base64," + base64.b64encode(raw).decode("ascii")

    return json.dumps({"imports": {
        "three": module("three", "three.module.min.js"),
        "three/addons/controls/OrbitControls.js": module("three", "OrbitControls.js"),
    }})


def _b64(a: np.ndarray, dtype: str) -> str:
    return base64.b64encode(np.ascontiguousarray(a, dtype=np.dtype(dtype).newbyteorder("<"))
                            .tobytes()).decode("ascii")


def _segments(names: tuple[str, ...], base: np.ndarray, tip: np.ndarray) -> dict[str, Any]:
    """A segment set; its drawn radius ~1.2 % of the body's size (0.4 to 2.2 cm)."""
    pts = np.concatenate([base[0], tip[0]]).astype(float)
    size = float(np.ptp(pts, axis=0).max()) if len(pts) else 1.0
    return {"names": list(names), "base": _b64(base, "f4"), "tip": _b64(tip, "f4"),
            "radius": round(min(max(0.012 * size, 0.004), 0.022), 4)}


def _points(scene: Scene) -> np.ndarray:
    pts = [scene.demo_base.reshape(-1, 3), scene.demo_tip.reshape(-1, 3)]
    if scene.link_poses is not None:
        pts.append(scene.link_poses[:, :, :3].reshape(-1, 3))
    if scene.im_tip is not None:
        pts += [scene.im_base.reshape(-1, 3), scene.im_tip.reshape(-1, 3)]
    p = np.concatenate(pts).astype(float)
    p = p[np.isfinite(p).all(axis=1)]
    return p if len(p) else np.zeros((1, 3))


def scene_json(scene: Scene, times: np.ndarray) -> dict[str, Any]:
    """The JSON the viewer reads (module doc)."""
    p = _points(scene)
    lo, hi = p.min(0), p.max(0)
    c = (lo + hi) / 2
    ext = float(max((hi - lo)[:2].max() / 2, 0.3))
    d: dict[str, Any] = {
        "title": scene.title, "frames": len(scene.rows), "dt": scene.dt,
        "times": [round(float(t), 6) for t in times],
        "bounds": [round(float(c[0]), 4), round(float(c[1]), 4), round(ext, 4)],
        "height": round(float(max(hi[2], 0.3)), 4), "foot_mark_height": FOOT_MARK_HEIGHT,
        "demonstrator": (_segments(scene.demo_names, scene.demo_base, scene.demo_tip)
                         if scene.demo_names else None),
        "fall_frame": scene.fall_row,
        "demonstration_frame": None,
        "series": [{"label": _LABELS.get(k, k), "values": _b64(v, "f4")}
                   for k, v in scene.series.items()],
    }
    T = scene.demonstration_steps
    if T:
        after = np.flatnonzero(scene.rows >= int(T) - 1)
        d["demonstration_frame"] = int(after[0]) if len(after) else None
    if scene.imitator_kind == "mesh":
        assert scene.meshes is not None and scene.link_poses is not None
        d["imitator"] = {
            "kind": "mesh", "links": list(scene.link_names),
            "parents": [int(x) for x in scene.link_parents],
            "poses": _b64(scene.link_poses, "f4"), "feet": list(scene.feet),
            "meshes": [{"link": m.link, "vertices": _b64(m.vertices, "f4"),
                        "faces": _b64(m.faces, "u2" if len(m.vertices) < 65536 else "u4"),
                        "wide": len(m.vertices) >= 65536,
                        "rgba": [round(float(x), 4) for x in m.rgba]}
                       for m in scene.meshes.links],
        }
    else:
        d["imitator"] = {"kind": "segments", "feet": [],
                         **_segments(scene.im_names, scene.im_base, scene.im_tip)}
    d["contacts"] = ({"names": list(scene.contact_names),
                      "segments": list(scene.contact_segments),
                      "flags": _b64(scene.contact, "u1")}
                     if scene.contact is not None and scene.contact_names else None)
    d["effects"] = ({"names": list(scene.effect_names), "target": _b64(scene.effect_target, "f4"),
                     "position": _b64(scene.effect_position, "f4")}
                    if scene.effect_target is not None else None)
    return d


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        text = ", ".join(_fmt(x) for x in v[:12])
        return f"[{text}{', ...' if len(v) > 12 else ''}] ({len(v)})" if len(v) > 12 else f"[{text}]"
    return str(v)


#: Summary entries the page leaves out: measured wall-clock times (the page is the same for
#: the same run, whatever the machine's load).
_TIMES = ("wall_time_s", "timing")


def summary_rows(summary: dict[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    """The summary as ``(dotted key, value)`` rows; a mapping of more than 12 numbers (per-joint
    rate limits, standing poses) in one row; wall-clock times left out."""
    rows: list[tuple[str, str]] = []
    for k, v in summary.items():
        if k in _TIMES:
            continue
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            if len(v) > 12 and all(isinstance(x, (int, float)) for x in v.values()):
                span = f"{min(v.values()):.4g} .. {max(v.values()):.4g}"
                rows.append((key, f"{len(v)} values, {span}"))
            else:
                rows += summary_rows(v, key + ".")
        else:
            rows.append((key, _fmt(v)))
    return rows


_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:0;color:#222;background:#fff}
header{padding:8px 14px;border-bottom:1px solid #ddd}
h1{font-size:17px;margin:0}
.sub{color:#666;font-size:12px}
#view{width:100%;height:62vh;min-height:340px;background:#f4f5f7}
#view canvas{display:block;width:100%;height:100%}
#bar{display:flex;gap:10px;align-items:center;padding:6px 14px;border-bottom:1px solid #ddd}
#frame{flex:1}
#frame-label{font-family:monospace;white-space:pre;font-size:12px}
#plots{display:flex;flex-wrap:wrap;gap:6px;padding:8px 14px}
.legend{padding:0 14px;font-size:12px;color:#555}
.legend b{display:inline-block;width:10px;height:10px;margin:0 4px 0 10px;vertical-align:middle}
table{border-collapse:collapse;margin:8px 14px;font-size:12px}
td{border-bottom:1px solid #eee;padding:2px 10px 2px 0;vertical-align:top}
td:first-child{font-family:monospace;color:#444}
#errors{display:none;background:#fdecea;color:#8a1f11;padding:6px 14px}
#view-state{display:none}
"""

_ERROR_HOOK = """window.__viewErrors=[];function __err(m){window.__viewErrors.push(String(m));
var e=document.getElementById('errors');if(e){e.style.display='block';e.textContent=
'replay error: '+window.__viewErrors.join('; ');}}
var __ce=console.error;console.error=function(){__err(Array.prototype.join.call(arguments,' '));
__ce.apply(console,arguments);};
window.addEventListener('error',function(e){__err(e.message||e);});
window.addEventListener('unhandledrejection',function(e){__err(e.reason);});"""


def render_page(scene: Scene, summary: dict[str, Any], times: np.ndarray) -> str:
    """The whole page (module doc)."""
    data = json.dumps(scene_json(scene, times), separators=(",", ":"), allow_nan=False)
    data = data.replace("</", "<\\/")
    rows = "\n".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                     for k, v in summary_rows(summary))
    notes = "".join(f"<div class='sub'>{html.escape(n)}</div>" for n in scene.notes)
    im = summary.get("imitator") or ""
    demo = summary.get("demonstrator") or ""
    legend = ("<div class='legend'><b style='background:#d9822b'></b>demonstrator "
              f"({html.escape(str(demo))})<b style='background:#3d6fb6'></b>imitator "
              f"({html.escape(str(im))})"
              + ("<b style='background:#c0392b'></b>demonstrator foot in contact"
                 if scene.contact is not None else "")
              + ("<b style='background:#1f5fa8'></b>robot foot on the ground" if scene.feet else "")
              + ("<b style='background:#e67e22'></b>effect target "
                 "<b style='background:#16a085'></b>effect position"
                 if scene.effect_target is not None else "")
              + " &nbsp; dashed: end of the demonstration; red band: fallen</div>")
    title = html.escape(f"bodymap: {scene.title}")
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>{title}</title>
<meta name="generator" content="bodymap (three.js {THREE_VERSION})">
<style>{_CSS}</style>
<script>{_ERROR_HOOK}</script>
<script type="importmap">{_import_map()}</script>
</head><body>
<header><h1>{title}</h1><div class="sub">{html.escape(str(demo))} &rarr; {html.escape(str(im))},
{len(scene.rows)} frames, dt {scene.dt:g} s. Drag to orbit, wheel to zoom, right-drag to pan;
space plays, arrow keys step.</div>{notes}</header>
<div id="errors"></div>
<div id="view"></div>
<div id="bar"><button id="play">play</button>
<input id="frame" type="range" min="0" max="0" step="1" value="0">
<span id="frame-label"></span>
<label>speed <select id="speed"><option>0.25</option><option>0.5</option>
<option selected>1</option><option>2</option><option>4</option></select></label>
<label><input id="follow" type="checkbox"> follow the robot</label></div>
{legend}
<div id="plots"></div>
<h2 style="font-size:15px;margin:8px 14px 0">Summary</h2>
<table>{rows}</table>
<pre id="view-state"></pre>
<script id="scene-data" type="application/json">{data}</script>
<script type="module">{_data_text("view", "viewer.js")}</script>
</body></html>
"""

"""The URDF file of a run's model: a paper body exported once per process, or a robot's own."""

from __future__ import annotations

import hashlib
import tempfile
from pathlib import Path
from typing import Any

from bodymap.body import Body

_URDF_CACHE: dict[str, Path] = {}


def urdf_for(model: Any) -> Path:
    """A URDF file for a paper body (exported once per process and content) or a URDF
    robot's own file."""
    if not isinstance(model, Body):
        return Path(model.path)
    from bodymap.urdf import export_urdf

    text = export_urdf(model)
    key = hashlib.sha1(text.encode()).hexdigest()[:12]
    if key not in _URDF_CACHE:
        d = Path(tempfile.mkdtemp(prefix="bodymap-urdf-"))
        path = d / f"{model.name}.urdf"
        path.write_text(text)
        _URDF_CACHE[key] = path
    return _URDF_CACHE[key]


__all__ = ["urdf_for"]

"""The run replay: one self-contained HTML page per run folder (``report.html``).

* :mod:`bodymap.view.meshes`: a URDF robot's visual meshes, simplified;
* :mod:`bodymap.view.scene`: what the page draws, from a run's trace and models;
* :mod:`bodymap.view.page`: the page (three.js vendored and inlined);
* :mod:`bodymap.view.folder`: ``report.html`` written with a run, or rebuilt from a folder;
* :mod:`bodymap.view.command`: ``bodymap view RUN_DIR``.
"""

from bodymap.view.folder import REPORT_FILE, view_folder, write_view

__all__ = ["REPORT_FILE", "view_folder", "write_view"]

"""Finding the correspondence for a robot no one has mapped (issue 18, the paper's future
work): :func:`propose_map` (a first map from the URDF), :func:`search_map` (CMA-ES over its
weights and offsets, scored by short retargets), :func:`compare_maps` (every metric of each
map on the same clips), :func:`agreement` (two maps of one robot, joint by joint).

Layout: :mod:`~bodymap.mapping.chains` (limb chains and landmarks),
:mod:`~bodymap.mapping.motions` (how a DOF moves them), :mod:`~bodymap.mapping.propose`
(the assignments), :mod:`~bodymap.mapping.writer` (the commented file),
:mod:`~bodymap.mapping.evaluate` (compare), :mod:`~bodymap.mapping.search` (CMA-ES),
:mod:`~bodymap.mapping.agreement`. The command is ``bodymap map`` (:mod:`bodymap.map_command`).
"""

from __future__ import annotations

from bodymap.mapping.agreement import Agreement, agreement
from bodymap.mapping.evaluate import compare_maps, metrics_table, run_metrics
from bodymap.mapping.propose import Proposal, propose_map
from bodymap.mapping.search import SearchResult, search_map
from bodymap.mapping.writer import proposal_toml

__all__ = [
           "Agreement",
           "Proposal",
           "SearchResult",
           "agreement",
           "compare_maps",
           "metrics_table",
           "proposal_toml",
           "propose_map",
           "run_metrics",
           "search_map",
]

"""Golden traces: the pinned runs (``golden_cases.CASES``) give the same arrays as when they
were recorded, to 1e-12 (absolute and relative), with the same keys and shapes; the only
keys a run may have beyond the pinned ones are the series recorded since
(``golden_cases.ADDED``)."""

from __future__ import annotations

import numpy as np
import pytest
from golden_cases import ADDED, CASES, GOLDEN, pinned

TOL = 1e-12


@pytest.mark.parametrize("name", sorted(CASES))
def test_trace_equals_golden(name):
    path = GOLDEN / f"{name}.npz"
    assert path.exists(), f"no golden trace {path}; run python tests/golden_cases.py {name}"
    with np.load(path) as f:
        golden = {k: f[k] for k in f.files}
    got = pinned(CASES[name]())
    assert sorted(set(got) - set(ADDED)) == sorted(golden)
    for key, want in golden.items():
        have = got[key]
        assert have.shape == want.shape, key
        np.testing.assert_allclose(have, want, rtol=TOL, atol=TOL, equal_nan=True,
                                   err_msg=f"{name}: {key}")

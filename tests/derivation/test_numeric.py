"""derivation.numeric decides ranks, conditions and null spaces as numpy.linalg does."""

import numpy as np
import pytest

from symkin.derivation import numeric


def _matrices():
    rng = np.random.default_rng(11)
    for m in range(1, 8):
        for n in (1, 2, 3):
            for r in range(min(m, n) + 1):
                for eps in (0.0, 1e-13, 1e-7):
                    a = (rng.standard_normal((m, r)) @ rng.standard_normal((r, n))
                         if r else np.zeros((m, n)))
                    yield a + eps * rng.standard_normal((m, n))


@pytest.mark.parametrize("a", list(_matrices()))
def test_numeric_agrees_with_numpy(a):
    rows = a.tolist()
    np.testing.assert_allclose(numeric.singular_values(rows), np.linalg.svd(a, compute_uv=False),
                               rtol=0, atol=1e-12 * max(1.0, np.abs(a).max()))
    assert numeric.rank(rows, 1e-9) == np.linalg.matrix_rank(a, tol=1e-9)
    assert (numeric.condition(rows) <= 1e8) == (np.linalg.cond(a) <= 1e8)
    _, s, vt = np.linalg.svd(a)
    basis = numeric.null_space(rows, 1e-9)
    assert len(basis) == vt.shape[0] - int(np.sum(s > 1e-9 * max(1.0, s[0])))
    if basis:
        b = np.array(basis).T
        np.testing.assert_allclose(b.T @ b, np.eye(b.shape[1]), atol=1e-12)
        assert np.abs(a @ b).max() < 1e-6


def test_determinant_and_product():
    assert numeric.determinant([[2.0]]) == 2.0
    assert numeric.determinant([[1.0, 2.0], [3.0, 4.0]]) == -2.0
    assert numeric.product([[1.0, 2.0]], [[3.0], [4.0]]) == [[11.0]]
    assert numeric.isfinite([[1.0, 2.0]]) and not numeric.isfinite([[1.0, float("nan")]])

"""Host alias table edge cases: a single texel, a single non-zero texel, all zero."""

from __future__ import annotations

import numpy as np
import pytest

from oracle.shader_checks.env_checks import implied_pmf
from vulkan_pt import _core


def test_single_texel_table_always_picks_it():
    q, alias, pmf, total = _core.build_alias_table(np.array([3.5]))
    assert total == 3.5
    assert q[0] == 1.0 and alias[0] == 0 and pmf[0] == 1.0
    np.testing.assert_array_equal(implied_pmf(q, alias), [1.0])


def test_single_nonzero_texel_gets_all_the_mass():
    w = np.zeros(37)
    w[11] = 2.0
    q, alias, pmf, total = _core.build_alias_table(w)
    assert total == 2.0
    p = implied_pmf(q, alias)
    np.testing.assert_allclose(p, w / w.sum(), atol=1e-6)
    assert pmf[11] == 1.0 and pmf.sum() == 1.0


def test_all_zero_weights_give_an_empty_table():
    q, alias, pmf, total = _core.build_alias_table(np.zeros(8))
    assert total == 0.0 and not pmf.any()
    np.testing.assert_array_equal(alias, np.arange(8))  # every bucket keeps itself
    assert (q == 1.0).all()


@pytest.mark.parametrize("bad", [[1.0, -1.0], [np.nan, 1.0], [np.inf], []])
def test_bad_weights_are_rejected(bad):
    with pytest.raises(ValueError):
        _core.build_alias_table(np.array(bad, dtype=np.float64))

"""`vpt converge`'s sizes (oracle/verdicts/convergence/converge.py): replicates per level spend at
least
``level_samples`` spp per pixel and never fewer than ``replicates``; a config whose replicates
would reach the next level's seeds is refused."""

from __future__ import annotations

import pytest

from oracle.verdicts.convergence.converge import MAX_REPLICATES, ConvergeConfig


@pytest.mark.parametrize("config", [ConvergeConfig(), ConvergeConfig.quick()],
                         ids=["full", "quick"])
def test_every_level_spends_at_least_level_samples(config):
    for spp in config.levels:
        k = config.replicates_at(spp)
        assert k >= config.replicates and k * spp >= config.level_samples
        # the least that does: one replicate fewer would miss one of the two bounds
        assert k == config.replicates or (k - 1) * spp < config.level_samples


def test_quick_reference_is_far_beyond_the_top_level():
    q = ConvergeConfig.quick()
    assert q.reference_spp * q.reference_replicates >= 128 * q.levels[-1]


def test_replicates_past_the_seed_stride_are_refused():
    with pytest.raises(ValueError, match="replicates per level"):
        ConvergeConfig(replicates=2, level_samples=MAX_REPLICATES + 1)
    with pytest.raises(ValueError, match="replicates per level"):
        ConvergeConfig(replicates=1)

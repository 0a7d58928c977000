"""The memory estimate's data size against the arrays' own shapes, and the refusal of a sweep that cannot fit."""

import jax
import pytest

from mjx_space import memory
from mjx_space.config import ConfigError
from mjx_space.experiments import load_config
from mjx_space.train import make_train


@pytest.mark.parametrize(
    "overrides",
    [{}, {"camera_yaw": "motor", "n_distractors": 3, "resolution": 8, "grid_n": 3, "modes": ["nominal", "dynamic"]}],
)
@pytest.mark.slow
def test_data_bytes_are_the_transitions_arrays(overrides):
    cfg = load_config("smoke", overrides={"n_transitions": 64, **overrides})
    shapes = jax.eval_shape(make_train(cfg).data, jax.random.PRNGKey(0))
    assert memory.data_bytes(cfg) == sum(x.size * x.dtype.itemsize for x in jax.tree.leaves(shapes))


def test_a_sweep_over_the_memory_this_process_may_use_is_refused_in_one_line():
    limit, where = memory.available()
    too_big = load_config("paper", overrides={"n_transitions": int(limit / (2 * 3 * 10 * 1600)) + 10_000})
    with pytest.raises(ConfigError) as e:
        memory.check(too_big, 2)
    assert "\n" not in str(e.value) and f"{limit / 1e9:.1f} GB" in str(e.value) and where in str(e.value)
    assert memory.check(load_config("smoke"), 2)["total"] < limit

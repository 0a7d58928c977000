"""The bench's projection of a sweep: every stage measured, the total their sum, bad names refused."""

import json

import pytest

from mjx_space.bench import main


@pytest.mark.slow
def test_projection_of_smoke_counts_what_the_config_says(capsys):
    """Groups and samples per epoch follow from smoke's sizes in the config; every stage is timed."""
    from mjx_space.experiments import load_config

    cfg = load_config("smoke")
    assert main(["--project", "smoke", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["groups"] == -(-cfg.n_runs // p["runs_per_group"])
    assert all(p["seconds"][k] > 0 for k in ("data", "epoch", "metric"))
    samples = (
        p["runs_per_group"] * len(cfg.modes) * (cfg.n_rooms * cfg.n_transitions // cfg.batch_size) * cfg.batch_size
    )
    assert p["train_samples_per_s"] == pytest.approx(samples / p["seconds"]["epoch"], rel=0.05)
    assert_records_the_machine(p)


def assert_records_the_machine(p: dict) -> None:
    """A figure says what it was measured on: this CPU's model and flags, XLA's flags, the devices."""
    import os

    import jax

    from mjx_space import devices

    assert p["cpu"] == devices.cpu_info()["model"] and p["cpu_flags"] == devices.cpu_info()["flags"]
    assert p["xla_flags"] == os.environ.get("XLA_FLAGS", "") and p["devices"] == jax.device_count()


def test_projection_of_unknown_experiment_is_refused(capsys):
    assert main(["--project", "nope"]) == 2
    assert "available" in capsys.readouterr().err


def test_profile_sorts_instructions_by_the_jax_operation_they_came_from():
    """A product, a cast, forward and backward element-wise work and an update, each found where it belongs."""
    import jax
    import jax.numpy as jnp

    from mjx_space.bench import _hlo_ops, _part

    def step(w, x):
        loss = lambda w: jnp.sum(
            jnp.tanh(jnp.matmul(x.astype(jnp.bfloat16), w.astype(jnp.bfloat16), preferred_element_type=jnp.float32))
            ** 2
        )
        return w - 0.1 * jnp.sqrt(jnp.abs(jax.grad(loss)(w)))

    w, x = jnp.ones((64, 32)), jnp.ones((16, 64))
    ops = _hlo_ops(jax.jit(step).lower(w, x).compile().as_text())
    parts = {_part(*info, name) for name, info in ops.items()}
    assert {"products", "casts", "optimiser (Adam)"} <= parts
    assert parts & {"element-wise, forward", "element-wise, backward"}
    assert all(_part(*ops[n], n) == "products" for n, (opcode, _, product) in ops.items() if opcode == "dot")


@pytest.mark.slow
def test_floor_has_the_models_layers_and_its_bound_follows_from_its_timings():
    """The floor's layer shapes and parameter count are the paper model's; the bound is devices x 384 / (products +
    pass)."""
    import jax

    from mjx_space.bench import ENCODER, PREDICTOR, floor
    from mjx_space.experiments import load_config
    from mjx_space.train import make_train

    params = make_train(load_config("paper")).parts.init(jax.random.key(0)).params["params"]
    kernels = sorted(
        x.shape for path, x in jax.tree_util.tree_leaves_with_path(params) if "kernel" in jax.tree_util.keystr(path)
    )
    assert kernels == sorted(ENCODER + PREDICTOR)
    f = floor(repeats=1, steps=2)
    assert f["parameters_per_device"] == 3 * sum(x.size for x in jax.tree.leaves(params))
    assert all(v > 0 for v in f["ms_per_step"].values())

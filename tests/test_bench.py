"""The bench's projection of a sweep: every stage measured, the total their sum, bad names refused."""

import json

import pytest

from mjx_space.bench import main


def test_projection_of_smoke_adds_up(capsys):
    assert main(["--project", "smoke", "--json"]) == 0
    p = json.loads(capsys.readouterr().out)
    assert p["groups"] == 1 and p["runs_per_group"] >= 1
    s, total = p["seconds"], p["projected_s"]
    assert all(s[k] > 0 for k in ("data", "epoch", "metric"))
    assert total["train"] == pytest.approx(2 * s["epoch"], abs=0.1)  # smoke has 2 epochs
    assert total["total"] == pytest.approx(total["compile"] + total["data"] + total["train"] + total["metric"], abs=0.3)
    samples = p["runs_per_group"] * 3 * (512 // 64) * 64  # runs x modes x steps x batch of one smoke epoch
    assert p["train_samples_per_s"] == pytest.approx(samples / s["epoch"], rel=0.05)


def test_projection_of_unknown_experiment_is_refused(capsys):
    assert main(["--project", "nope"]) == 2
    assert "available" in capsys.readouterr().err


def test_profile_sorts_instructions_by_the_jax_operation_they_came_from():
    """A product, a cast, forward and backward element-wise work and an update, each found where it belongs."""
    import jax
    import jax.numpy as jnp

    from mjx_space.bench import _hlo_ops, _part

    def step(w, x):
        loss = lambda w: jnp.sum(jnp.tanh(jnp.matmul(x.astype(jnp.bfloat16), w.astype(jnp.bfloat16),
                                                     preferred_element_type=jnp.float32)) ** 2)
        return w - 0.1 * jnp.sqrt(jnp.abs(jax.grad(loss)(w)))

    w, x = jnp.ones((64, 32)), jnp.ones((16, 64))
    ops = _hlo_ops(jax.jit(step).lower(w, x).compile().as_text())
    parts = {_part(*info, name) for name, info in ops.items()}
    assert {"products", "casts", "optimiser (Adam)"} <= parts
    assert parts & {"element-wise, forward", "element-wise, backward"}
    assert all(_part(*ops[n], n) == "products" for n, (opcode, _, product) in ops.items() if opcode == "dot")

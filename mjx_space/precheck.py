"""The chosen components tried at the sizes the run gives them before a sweep does any work: a plugin that breaks its
protocol, or a schedule whose worlds' sensations differ in size, is one line, exit 2.

Every check traces the component with `jax.eval_shape` (nothing is computed, so the real sizes cost nothing): an
exploration at a room's n_transitions, the world's sense on both ends of those moves, the network at the batch's size
and its encoder on the evaluation grid, each measure on the grid. The shapes and dtypes it gives are compared with what
the pipeline reads; an exception raised while tracing it is reported the same way. The types are `mjx_space.types`.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from mjx_space.body import Body
from mjx_space.choices import READS, ConfigError, first_line
from mjx_space.config import Config
from mjx_space.explore import motor_grid
from mjx_space.measures import measure
from mjx_space.plugins import get
from mjx_space.results import DIMS, METRICS, POSE_METRICS, SHARES
from mjx_space.room import HALF_SIZE
from mjx_space.train import SENSED, make_train
from mjx_space.types import HOP, Exploration, Moves, Network, Objective, SensorPose, World

SHAPE = jax.ShapeDtypeStruct


def _shape(x) -> str:
    return f"{tuple(x.shape)} {x.dtype}" if hasattr(x, "shape") else type(x).__name__


def _trace(what: str, fn, *args):
    try:
        return jax.eval_shape(fn, *args)
    except ConfigError:
        raise
    except Exception as e:  # the component's own failure, in one line
        raise ConfigError(f"{what}: fails when traced ({first_line(e)})") from None


def _expect(what: str, x, shape: tuple, kind: str) -> None:
    ok = (
        hasattr(x, "shape")
        and tuple(x.shape) == shape
        and (jnp.issubdtype(x.dtype, jnp.floating) if kind == "float" else x.dtype == jnp.dtype(kind))
    )
    if not ok:
        raise ConfigError(f"{what}: gives {_shape(x)}, expected {shape} {kind}")


def _base_in_room(name: str, explore_fn, spec: Exploration) -> None:
    """ConfigError (one line) when an exploration moves the base beyond the hops the room leaves room for (a few real
    draws)."""
    try:
        base = np.asarray(explore_fn(jax.random.key(0), n=64, spec=spec).base)[..., :2]
    except Exception as e:  # its own failure on real draws, in one line
        raise ConfigError(f"exploration '{name}': fails on 64 draws ({first_line(e)})") from None
    far = float(np.max(np.abs(base))) if base.size else 0.0
    if not np.isfinite(far) or far > HOP + 1e-5:
        raise ConfigError(
            f"exploration '{name}': moves the base {far:.2f} m from the room's centre in x or y; a base must "
            f"stay within +-{HOP:g} m (the walls are at +-{HALF_SIZE:g} m and the arm reaches {HOP:g} m)"
        )


def check(cfg: Config) -> None:
    """ConfigError (one line) naming the first component that breaks its protocol at the sizes the run gives it."""
    body, spec = Body.of(cfg), Exploration.of(cfg)
    key = SHAPE((2,), jnp.uint32)
    w = get("world", cfg.world)
    if not isinstance(w, World):
        raise ConfigError(f"world '{cfg.world}': registered a {type(w).__name__}, expected a mjx_space.types.World")
    dim_s = w.dim_s(cfg.resolution)
    dims = {get("world", c.world).dim_s(c.resolution) for _, c, _ in cfg.phases()}
    if len(dims) > 1:
        raise ConfigError(
            f"schedule: its worlds' sensations differ in size ({', '.join(map(str, sorted(dims)))} values): the "
            "network's input cannot change during training"
        )
    n, b = cfg.n_transitions, cfg.batch_size
    for name in cfg.modes:
        moves = _trace(
            f"exploration '{name}' (n = {n:,})",
            lambda k: get("exploration", name)(jax.random.wrap_key_data(k), n=n, spec=spec),
            key,
        )
        if not isinstance(moves, Moves):
            raise ConfigError(f"exploration '{name}': gives a {type(moves).__name__}, expected a mjx_space.types.Moves")
        _expect(f"exploration '{name}': m", moves.m, (2, n, body.n_motors), "float32")
        _expect(f"exploration '{name}': base", moves.base, (2, n, 2 + (cfg.hop_z > 0)), "float32")
        if body.turns:
            _expect(f"exploration '{name}': turn", moves.turn, (2, n), "float32")
        _base_in_room(name, get("exploration", name), spec)
    env = _trace(f"world '{cfg.world}': sample", lambda k: w.sample(jax.random.wrap_key_data(k), spec), key)
    z = SHAPE((2, n), jnp.float32) if body.dim_p == 3 or cfg.hop_z > 0 else None
    yaw = SHAPE((2, n), jnp.float32) if body.turns else None
    s = _trace(
        f"world '{cfg.world}': sense (on 2 x {n:,} poses)",
        lambda e, pose: w.sense(e, pose, cfg.resolution),
        env,
        SensorPose(SHAPE((2, n, 2), jnp.float32), z, yaw),
    )
    _expect(f"world '{cfg.world}': sense", s, (2, n, cfg.resolution, cfg.resolution, w.channels), "uint8")
    network = get("network", cfg.network)
    if not isinstance(network, Network):
        raise ConfigError(
            f"network '{cfg.network}': registered a {getattr(network, '__name__', type(network).__name__)}, expected a "
            "mjx_space.types.Network (register Network(make=..., ...), not the Flax module itself: docs/extending.md)"
        )
    model = network.make(cfg, body, dim_s, "float32")
    n_grid = len(motor_grid(cfg.grid_n, body.n_motors))
    m, ss = SHAPE((b, body.n_motors), jnp.float32), SHAPE((b, dim_s), jnp.float32)
    at_b = f"(a batch of {b})"
    params = _trace(
        f"network '{cfg.network}': init {at_b}",
        lambda k, x, y: model.init(jax.random.wrap_key_data(k), x, y, x),
        key,
        m,
        ss,
    )
    h = _trace(f"network '{cfg.network}': encode {at_b}", lambda p, x: model.apply(p, x, method="encode"), params, m)
    _expect(f"network '{cfg.network}': encode {at_b}", h, (b, cfg.dim_h), "float")
    grid = SHAPE((n_grid, body.n_motors), jnp.float32)
    h = _trace(
        f"network '{cfg.network}': encode (the {n_grid:,} grid states)",
        lambda p, x: model.apply(p, x, method="encode"),
        params,
        grid,
    )
    _expect(f"network '{cfg.network}': encode (the {n_grid:,} grid states)", h, (n_grid, cfg.dim_h), "float")
    pred = _trace(f"network '{cfg.network}' {at_b}", lambda p, x, y: model.apply(p, x, y, x), params, m, ss)
    _expect(f"network '{cfg.network}': its prediction of s_t+1 {at_b}", pred, (b, dim_s), "float")
    objective = get("objective", cfg.objective)
    if not isinstance(objective, Objective):
        raise ConfigError(
            f"objective '{cfg.objective}': registered a {type(objective).__name__}, "
            "expected a mjx_space.types.Objective"
        )
    if objective.reads not in READS:
        raise ConfigError(f"objective '{cfg.objective}': reads {objective.reads!r}, expected one of {READS}")
    if not set(objective.trains_on_h) <= {"t", "tp1"}:
        raise ConfigError(
            f"objective '{cfg.objective}': trains_on_h {objective.trains_on_h!r}, expected some of ('t', 'tp1')"
        )
    if objective.reads == "s" and (objective.head is None or cfg.schedule):
        why = "no head to read them with" if objective.head is None else "a schedule's path of h reads the motor grid"
        raise ConfigError(f"objective '{cfg.objective}': reads h from sensations, but {why}")
    train = make_train(cfg)
    parts = train.parts
    state = _trace(f"objective '{cfg.objective}': init", lambda k: parts.init(jax.random.wrap_key_data(k)), key)
    loss = _trace(f"objective '{cfg.objective}': loss {at_b}", parts.loss, state.params, m, ss, m, ss)
    _expect(f"objective '{cfg.objective}': loss {at_b}", loss, (), "float")
    if objective.reads == "s":
        seen = _trace(f"objective '{cfg.objective}': views", lambda k: train.views(jax.random.wrap_key_data(k)), key)
        _expect(f"objective '{cfg.objective}': views", seen.grid, (cfg.n_rooms, n_grid, dim_s), "uint8")
        metrics = _trace(
            f"objective '{cfg.objective}': evaluate", lambda p, v: train.evaluate(p, v), state.params, seen
        )
        _expect(f"objective '{cfg.objective}': h", metrics["h"], (cfg.n_rooms * n_grid, cfg.dim_h), "float")
    taken = set(METRICS + POSE_METRICS + SHARES + DIMS) | {"final_loss", "run", "mode"}
    taken |= set(SENSED) if objective.reads == "s" else set()
    for name in cfg.measures:
        out = _trace(
            f"measure '{name}' (on the {n_grid:,} grid states)",
            measure(name),
            SHAPE((n_grid, cfg.dim_h), jnp.float32),
            SHAPE((n_grid, body.dim_p), jnp.float32),
            SHAPE((n_grid, body.n_motors), jnp.float32),
        )
        if not isinstance(out, dict) or not out:
            raise ConfigError(f"measure '{name}': gives {type(out).__name__}, expected a dict of named scalars")
        for k, v in out.items():
            _expect(f"measure '{name}': '{k}'", v, (), "float")
            if k in taken:
                raise ConfigError(
                    f"measure '{name}': the name '{k}' is taken (by a recorded number or another measure)"
                )
            taken.add(k)

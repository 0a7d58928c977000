"""Training: MSE + Adam with per-epoch exponential decay; one epoch is a lax.scan over shuffled batches.

`make_train(cfg)` returns the one definition of a run: pure functions of PRNG keys and pytrees
(purejaxrl style). A run's key gives its data and its initial states:
  data(key) -> Transitions (every mode), start(key) -> TrainState (every mode),
  chunk(state, data, n_epochs) -> (state, losses), evaluate(params) -> metrics  (one mode; vmap over modes),
  heldout(key) -> Transitions (every mode), heldout_loss(params, data) -> the loss on them (one mode),
  views(key) -> Views (the pictures of the grid in the run's rooms: evaluate's second argument where h reads them),
and `experiment(key)` = data + start + all epochs + the metric as one program. The evaluation
protocol is `make_evaluate(cfg)`; `Train.parts` holds the pieces (model, optimiser, batches)
for tests and the bench. The sweep compiles the
same pieces in chunks (`mjx_space.run`), so both give the same numbers.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, NamedTuple

import jax
import jax.numpy as jnp
import optax
from flax import struct

from mjx_space.body import Body, pose_embedding, sensor_position
from mjx_space.builtin_worlds import world
from mjx_space.config import Config
from mjx_space.devices import precision_for
from mjx_space.explore import (
    Exploration,
    Transitions,
    explore_program,
    grid_poses,
    grid_positions,
    motor_sample,
    rooms_of,
    views,
)
from mjx_space.measures import measure
from mjx_space.metric import dissimilarity, explained, project_positions, singular_values
from mjx_space.model import Network, scale_sensation
from mjx_space.objectives import PREDICT, mse
from mjx_space.plugins import get as get_component
from mjx_space.types import Apply, Batch, Objective
from mjx_space.warp import warp_positions

ROOM_MEDIAN = "D0_room_median"  # recorded for an objective that reads sensations
SENSED = {ROOM_MEDIAN: "the median over the run's rooms of D0 of h seen in that room alone"}
HELDOUT_DRAW = 1  # explore_program's draw of a run's held-out transitions (0 is its training data's)


@struct.dataclass
class TrainState:
    """Everything training needs to continue: parameters, optimiser state, epochs done, key."""

    params: Any
    opt_state: Any
    epoch: jax.Array
    key: jax.Array


class Parts(NamedTuple):
    """The pieces a run is built from, for tests and the bench: not needed to run one."""

    model: Any
    init: Callable
    batches: Callable
    batch: Callable
    loss: Callable
    optimizer: optax.GradientTransformation
    schedule: optax.Schedule


class Train(NamedTuple):
    """The pure functions of one configuration: a run's API, and the parts it is built from."""

    data: Callable
    start: Callable
    chunk: Callable
    evaluate: Callable
    experiment: Callable
    steps_per_epoch: int
    parts: Parts
    heldout: Callable
    heldout_loss: Callable
    views: Callable


class Views(NamedTuple):
    """What the eye sees in a run's rooms, for an objective whose h is read from sensations (`Objective.reads` "s"):
    the grid's motor states in each room (n_rooms, G, dim_s) and the motor sample's in the first (S, dim_s), uint8."""

    grid: jax.Array
    sample: jax.Array


def make_views(cfg: Config) -> Callable[[jax.Array], Views]:
    """views(key): the pictures of the grid's poses in each of the run's rooms (those its data key draws) and of the
    motor sample in the first, the base at the origin."""
    body = Body.of(cfg)
    spec = Exploration.of(cfg)
    grid_m = motor_grid_of(cfg, body)
    sample_m = motor_sample(body.n_motors)

    def of(key: jax.Array) -> Views:
        rooms = rooms_of(jax.random.fold_in(key, 0), spec)[0]
        first = jax.tree.map(lambda x: x[:1], rooms)
        return Views(views(rooms, grid_m, spec), views(first, sample_m, spec)[0])

    return of


def motor_grid_of(cfg: Config, body: Body) -> jax.Array:
    """The evaluation grid's motor states of cfg."""
    return (grid_poses if body.turns else grid_positions)(cfg.grid_n, body)[0]


def reads_sensations(cfg: Config) -> bool:
    """Whether cfg's objective reads h from sensations (its evaluation needs the run's `Views`)."""
    return objective_of(cfg).reads == "s"


def alphas_profile(cfg: Config) -> jax.Array:
    """The alphas of the dissimilarity profile, always including 0 and 10."""
    return jnp.linspace(0.0, 10.0, cfg.n_alphas)


def network_of(cfg: Config) -> Network:
    """The network a Config picks (registered by name)."""
    return get_component("network", cfg.network)


def objective_of(cfg: Config) -> Objective:
    """The objective a Config picks (registered by name)."""
    return get_component("objective", cfg.objective)


def network_params(cfg: Config, params: Any) -> Any:
    """The network's parameters within a run's: all of them, or those beside the objective's head."""
    return params["net"] if objective_of(cfg).head is not None else params


def make_encode(cfg: Config) -> Callable:
    """encode(params, m, s) -> h at float32 products: the network's encode(m), or for an objective that reads
    sensations the head's encode of s (uint8, scaled here)."""
    body = Body.of(cfg)
    dim_s = world(cfg.world).dim_s(cfg.resolution)
    objective = objective_of(cfg)
    if objective.reads == "s":
        head = objective.head(cfg, body, dim_s, "float32")
        return lambda params, m, s: head.apply(params["head"], scale_sensation(s), method="encode")
    exact = network_of(cfg).make(cfg, body, dim_s, "float32")
    return lambda params, m, s: exact.apply(network_params(cfg, params), m, method="encode")


def make_evaluate(cfg: Config) -> Callable:
    """The evaluation: h of the motor grid (float32 products whatever trained it) against the true positions."""
    body = Body.of(cfg)
    network = network_of(cfg)
    encode = make_encode(cfg)
    sensed = reads_sensations(cfg)
    trained_on_h = objective_of(cfg).trains_on_h
    measures = [measure(name) for name in cfg.measures]
    if body.turns:
        grid_m, grid_pose = grid_poses(cfg.grid_n, body)
        grid_p, grid_c = grid_pose[:, :2], pose_embedding(grid_pose[:, :2], grid_pose[:, 2])
    else:
        grid_m, grid_p = grid_positions(cfg.grid_n, body)
    alphas = alphas_profile(cfg)

    def evaluate(params, seen: Views | None = None) -> dict[str, jax.Array]:
        """h on the motor grid against the true positions: D0, D10, the profile, singular values (of h, p, the first
        layer's weights on h); h, A p + b and the grid.

        With a warp, D0_warp and D10_warp against W(p) (measures of their own). With a turning camera also against
        the egocentric configuration (x, y, r cos yaw, r sin yaw): D0_pose, D10_pose, profile_pose; the share of h's
        variance linear in the position and in the configuration (r2_position, r2_pose), and the grid's yaws.

        An objective that reads sensations needs the run's `Views` (seen): h is then that of the grid's pictures in
        every room, pooled (the grid repeated once a room, one affine fit for all), and D0_room_median, the median over
        the rooms of each room's own D0, is a measure of its own."""
        if sensed and seen is None:
            raise ValueError(f"objective {cfg.objective!r} reads h from sensations: evaluate needs the run's views")
        m_at, p_at, rooms = grid_m, grid_p, 1
        if sensed:
            rooms = seen.grid.shape[0]
            m_at, p_at = jnp.tile(grid_m, (rooms, 1)), jnp.tile(grid_p, (rooms, 1))
            h = encode(params, m_at, seen.grid.reshape(-1, seen.grid.shape[-1]))
        else:
            h = encode(params, grid_m, None)
        profile = dissimilarity(h, p_at, alphas)  # alphas run from 0 to 10: D0 and D10 are its ends
        pose, extra = {}, {}
        if sensed:
            per_room = jax.vmap(lambda x: dissimilarity(x, grid_p, alphas[:1])[0])(h.reshape(rooms, -1, h.shape[-1]))
            extra["measures"] = {ROOM_MEDIAN: jnp.median(per_room)}
        if network.weights_on_h is not None and not sensed and trained_on_h:
            w = dict(zip(("t", "tp1"), network.weights_on_h(network_params(cfg, params), cfg.dim_h), strict=True))
            extra = {f"sv_w_{k}": jnp.linalg.svd(w[k], compute_uv=False) for k in trained_on_h}
        if measures:
            extra["measures"] = extra.get("measures", {}) | {
                k: jnp.asarray(v, jnp.float32) for f in measures for k, v in f(h, p_at, m_at).items()
            }
        if cfg.warp:
            warped = dissimilarity(h, warp_positions(p_at, cfg.warp), alphas)
            extra["measures"] = extra.get("measures", {}) | {"D0_warp": warped[0], "D10_warp": warped[-1]}
        if body.turns:
            c_at, yaw_at = jnp.tile(grid_c, (rooms, 1)), jnp.tile(grid_pose[:, 2], rooms)
            profile_pose = dissimilarity(h, c_at, alphas)
            pose = {
                "D0_pose": profile_pose[0],
                "D10_pose": profile_pose[-1],
                "profile_pose": profile_pose,
                "r2_position": explained(h, p_at),
                "r2_pose": explained(h, c_at),
                "grid_yaw": yaw_at,
            }
        return (
            pose
            | extra
            | {
                "D0": profile[0],
                "D10": profile[-1],
                "profile": profile,
                "sv_h": singular_values(h),
                "sv_p": singular_values(p_at),
                "h": h,
                "q": project_positions(h, p_at),
                "grid_m": m_at,
                "grid_p": p_at,
            }
        )

    return evaluate


def jacobian_singular_values(encode: Callable, m: jax.Array) -> jax.Array:
    """The singular values of dh/dm at each motor state of m, averaged over them: the directions in which h moves when
    the motors do, which the agent itself could compute."""
    jac = jax.vmap(jax.jacfwd(lambda x: encode(x[None])[0]))(m)
    return jnp.mean(jnp.linalg.svd(jac, compute_uv=False), axis=0)


def make_evaluate_sample(cfg: Config) -> Callable:
    """h on the fixed sample of motor states (`explore.motor_sample`), the sample's positions, and the mean singular
    values of the Jacobian dh/dm over it; a program of its own, so that the grid's numbers stay those of before."""
    body = Body.of(cfg)
    encode = make_encode(cfg)
    sensed = reads_sensations(cfg)
    sample_m = motor_sample(body.n_motors)
    sample_p = sensor_position(sample_m, jnp.zeros(2), body)

    def evaluate_sample(params, seen: Views | None = None) -> dict[str, jax.Array]:
        """h on the sample, its m and p, and the Jacobian's singular values; an objective that reads sensations gets h
        of the sample's pictures in the run's first room (seen) and no Jacobian (its h is not a function of m)."""
        if sensed:
            if seen is None:
                raise ValueError(f"objective {cfg.objective!r} reads h from sensations: the sample needs the views")
            return {"sample_h": encode(params, sample_m, seen.sample), "sample_m": sample_m, "sample_p": sample_p}
        of_m = lambda m: encode(params, m, None)  # noqa: E731
        return {
            "sample_h": of_m(sample_m),
            "sample_m": sample_m,
            "sample_p": sample_p,
            "sv_jac": jacobian_singular_values(of_m, sample_m),
        }

    return evaluate_sample


def make_train(cfg: Config) -> Train:
    """Build the model, optimiser and the pure training functions for cfg (precision "auto": this machine's,
    `precision_for`)."""
    body = Body.of(cfg)
    network = network_of(cfg)
    dim_s = world(cfg.world).dim_s(cfg.resolution)
    model = network.make(cfg, body, dim_s, precision_for(cfg.precision))
    n_samples = cfg.n_rooms * cfg.n_transitions
    steps = n_samples // cfg.batch_size
    if steps < 1:
        raise ValueError(f"batch_size: {cfg.batch_size} is larger than the {n_samples} transitions of a run")
    schedule = optax.exponential_decay(
        cfg.lr, transition_steps=steps, decay_rate=cfg.lr_final_ratio ** (1 / cfg.n_epochs), staircase=True
    )
    tx = optax.adam(schedule)
    evaluate = make_evaluate(cfg)
    exploration = Exploration.of(cfg)

    objective = objective_of(cfg)
    head = objective.head(cfg, body, dim_s, precision_for(cfg.precision)) if objective.head is not None else None

    def init(key: jax.Array) -> TrainState:
        """The network's initial weights from key (the objective's head, if any, from a key of its own beside them)."""
        k_init, k_train = jax.random.split(key)
        m = jnp.zeros((1, body.n_motors))
        params = model.init(k_init, m, jnp.zeros((1, dim_s)), m)
        if head is not None:
            on = jnp.zeros((1, dim_s if objective.reads == "s" else cfg.dim_h))
            params = {"net": params, "head": head.init(jax.random.fold_in(k_init, 1), on)}
        return TrainState(params, tx.init(params), jnp.int32(0), k_train)

    def start(key: jax.Array) -> TrainState:
        """A run's initial state for every mode of cfg, the same for all: the modes of a run start alike."""
        state = init(jax.random.fold_in(key, 1))
        return jax.tree.map(lambda x: jnp.broadcast_to(x, (len(cfg.modes),) + x.shape), state)

    error = network.loss if network.loss is not None else mse

    def bound(params) -> Apply:
        """The network (and the objective's head) bound to a run's parameters, as an objective's loss calls them."""
        net = params["net"] if head is not None else params
        return Apply(
            predict=lambda m_t, s_t, m_tp1: model.apply(net, m_t, s_t, m_tp1),
            encode=lambda m: model.apply(net, m, method="encode"),
            head=(lambda h: head.apply(params["head"], h)) if head is not None else None,
            error=error,
        )

    def loss_fn(params, m_t, s_t, m_tp1, s_tp1):
        """The objective's loss on one batch, sensations scaled (the paper's: the network's loss, the mean squared
        error unless it brings its own, of the predicted s_t+1)."""
        return (objective.loss or PREDICT.loss)(bound(params), Batch(m_t, s_t, m_tp1, s_tp1))

    noisy = cfg.noise_motor > 0 or cfg.noise_sensor > 0

    def batch(data: Transitions, idx: jax.Array, key: jax.Array | None) -> tuple[jax.Array, ...]:
        """The network's inputs and target for the samples idx: (m_t, s_t, m_t+1, s_t+1), sensations scaled.

        With noise_motor or noise_sensor, Gaussian noise of that std is added to the motor states
        and to both scaled sensations (fresh noise every step, from key); the world's data stay clean.
        """
        m_t, m_tp1 = data.m_t[idx], data.m_tp1[idx]
        s_t, s_tp1 = scale_sensation(data.s_t[idx]), scale_sensation(data.s_tp1[idx])
        if key is None:
            return m_t, s_t, m_tp1, s_tp1
        k = jax.random.split(key, 4)
        add = lambda x, std, kk: x + std * jax.random.normal(kk, x.shape, x.dtype) if std > 0 else x
        return (
            add(m_t, cfg.noise_motor, k[0]),
            add(s_t, cfg.noise_sensor, k[1]),
            add(m_tp1, cfg.noise_motor, k[2]),
            add(s_tp1, cfg.noise_sensor, k[3]),
        )

    def batch_step(carry, xs, data: Transitions):
        params, opt_state = carry
        idx, key = xs if noisy else (xs, None)
        loss, grads = jax.value_and_grad(loss_fn)(params, *batch(data, idx, key))
        updates, opt_state = tx.update(grads, opt_state, params)
        return (optax.apply_updates(params, updates), opt_state), loss

    def batches(state: TrainState) -> jax.Array:
        """The sample indices of the next epoch's batches, (steps, batch_size): a fresh shuffle per epoch."""
        perm = jax.random.permutation(jax.random.fold_in(state.key, state.epoch), n_samples)
        return perm[: steps * cfg.batch_size].reshape(steps, cfg.batch_size)

    def noise_keys(state: TrainState) -> jax.Array:
        """One key per step of the next epoch, for the noise (independent of the shuffle's key)."""
        return jax.random.split(jax.random.fold_in(jax.random.fold_in(state.key, state.epoch), 1), steps)

    def epoch(state: TrainState, data: Transitions) -> tuple[TrainState, jax.Array]:
        xs = (batches(state), noise_keys(state)) if noisy else batches(state)
        (params, opt_state), losses = jax.lax.scan(
            lambda c, x: batch_step(c, x, data), (state.params, state.opt_state), xs
        )
        return state.replace(params=params, opt_state=opt_state, epoch=state.epoch + 1), jnp.mean(losses)

    def still(state: TrainState, data: Transitions) -> tuple[TrainState, jax.Array]:
        """An epoch of an objective that does not train: the weights kept, the prediction's loss on its first batch."""
        loss = PREDICT.loss(bound(state.params), Batch(*batch(data, batches(state)[0], None)))
        return state.replace(epoch=state.epoch + 1), loss

    def chunk(state: TrainState, data: Transitions, n_epochs: int) -> tuple[TrainState, jax.Array]:
        """n_epochs more epochs; the mean training loss of each."""
        step = epoch if objective.loss is not None else still
        return jax.lax.scan(lambda s, _: step(s, data), state, None, length=n_epochs)

    def data(key: jax.Array) -> Transitions:
        """A run's transitions for every mode of cfg: (n_modes, N, ...), as the objective prepares them (one key for
        every mode, so that the modes stay paired)."""
        out = explore_program(jax.random.fold_in(key, 0), exploration)[1]
        if objective.prepare is None:
            return out
        k = jax.random.fold_in(key, 2)
        return jax.vmap(lambda d: objective.prepare(k, d, cfg.n_rooms))(out)

    heldout_spec = dataclasses.replace(exploration, n_transitions=max(cfg.n_heldout, 1))

    def heldout(key: jax.Array) -> Transitions:
        """A run's held-out transitions for every mode: n_heldout a room in the run's own rooms, from other motor draws
        and hops than its training data's, prepared as those are."""
        out = explore_program(jax.random.fold_in(key, 0), heldout_spec, draw=HELDOUT_DRAW)[1]
        if objective.prepare is None:
            return out
        k = jax.random.fold_in(key, 2 + HELDOUT_DRAW)
        return jax.vmap(lambda d: objective.prepare(k, d, cfg.n_rooms))(out)

    def heldout_loss(params, data: Transitions) -> jax.Array:
        """The run's loss (its objective's; the prediction's for one that does not train) on held-out transitions of one
        mode: the mean over their whole batches, in order."""
        n = data.m_t.shape[0] // cfg.batch_size
        idx = jnp.arange(n * cfg.batch_size).reshape(n, cfg.batch_size)
        return jnp.mean(jax.lax.map(lambda i: loss_fn(params, *batch(data, i, None)), idx))

    views = make_views(cfg)

    def experiment(key: jax.Array) -> tuple[jax.Array, dict[str, jax.Array]]:
        """One whole run, pure in its key: data, training of every mode, metrics. Returns (losses, metrics)."""
        states, losses = jax.vmap(chunk, in_axes=(0, 0, None))(start(key), data(key), cfg.n_epochs)
        seen = views(key) if objective.reads == "s" else None
        return losses, jax.vmap(evaluate, in_axes=(0, None))(states.params, seen)

    return Train(
        data,
        start,
        chunk,
        evaluate,
        experiment,
        steps,
        Parts(model, init, batches, batch, loss_fn, tx, schedule),
        heldout,
        heldout_loss,
        views,
    )

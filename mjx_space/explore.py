"""Exploration: the three modes of the paper, the transitions they produce, and the evaluation grid."""

from __future__ import annotations

import functools
from typing import Any

import jax
import jax.numpy as jnp
import numpy as np
from flax import struct
from scipy.stats import qmc

from mjx_space.body import DEFAULT, N_MOTORS, Body, sensor_pose, sensor_position
from mjx_space.builtin_worlds import world
from mjx_space.checks import check_positive_int
from mjx_space.choices import HOP_Z_MAX, MAX_GRID, MODES, QMC_POINTS, STATIC_BASES
from mjx_space.plugins import get as get_component
from mjx_space.plugins import names as plugin_names
from mjx_space.plugins import register
from mjx_space.room import Style
from mjx_space.scene import EYE_HEIGHT, SensorPose
from mjx_space.types import HOP, Exploration, Moves
from mjx_space.warp import swirl


def mode_index(mode: str | int) -> int:
    """The index of a built-in exploration mode, by name or index; ValueError for anything else."""
    if isinstance(mode, str) and mode in MODES:
        return MODES.index(mode)
    if isinstance(mode, int) and not isinstance(mode, bool) and 0 <= mode < len(MODES):
        return mode
    raise ValueError(f"mode: expected one of {MODES} (or 0..{len(MODES) - 1}), got {mode!r}")


def mode_name(mode: str | int) -> str:
    """An exploration's registered name, from a name or a built-in mode's index; ValueError for anything else."""
    if isinstance(mode, str) and mode in plugin_names("exploration"):
        return mode
    if isinstance(mode, int) and not isinstance(mode, bool):
        return MODES[mode_index(mode)]
    raise ValueError(f"mode: expected one of {plugin_names('exploration')} (or 0..{len(MODES) - 1}), got {mode!r}")


@struct.dataclass
class Transitions:
    """Sensorimotor transitions (m_t, s_t, m_t+1, s_t+1) and, for evaluation only, the truth.

    Sensations s are uint8 images flattened to R*R*3 values (the network scales them to [-1, 1]); p are the sensor's
    egocentric positions (relative to the base at that time step, in its frame; (x, y) for the planar arm, (x, y, z) for
    a body that moves the sensor in 3-D), yaw the camera's egocentric yaw (0 for the fixed camera), turn the base's
    world yaw (0 unless the camera turns), base (x, y), and its height (x, y, z) for a flying base. The eye is at base +
    rot(turn) p, looking along turn + yaw."""

    m_t: jax.Array  # (N, n_motors)
    s_t: jax.Array  # (N, 768) uint8
    m_tp1: jax.Array  # (N, n_motors)
    s_tp1: jax.Array  # (N, 768) uint8
    p_t: jax.Array  # (N, 2 or 3) egocentric
    p_tp1: jax.Array  # (N, 2 or 3) egocentric
    base_t: jax.Array  # (N, 2 or 3) world
    base_tp1: jax.Array  # (N, 2 or 3) world
    yaw_t: jax.Array  # (N,) egocentric
    yaw_tp1: jax.Array  # (N,) egocentric
    turn_t: jax.Array  # (N,) world
    turn_tp1: jax.Array  # (N,) world


def bases(key: jax.Array, mode: jax.Array | int, n: int, static_base: str = "origin") -> tuple[jax.Array, jax.Array]:
    """Base positions at t and t+1 for n transitions in one room: the defining rule of each mode.

    nominal: one hop, then both motor states from there; static: the base never moves in the room, at the origin
    ("origin", as the reference ran it) or at one hop drawn for the room ("room", as an earlier version of the
    reference); dynamic: an independent hop between m_t and m_t+1. `mode` may be traced."""
    if static_base not in STATIC_BASES:
        raise ValueError(f"static_base: expected one of {STATIC_BASES}, got {static_base!r}")
    k1, k2 = jax.random.split(key)
    hop_t = jax.random.uniform(k1, (n, 2), minval=-HOP, maxval=HOP)
    hop_tp1 = jax.random.uniform(k2, (n, 2), minval=-HOP, maxval=HOP)
    if static_base == "room":
        still = jax.random.uniform(jax.random.fold_in(key, 1), (2,), minval=-HOP, maxval=HOP)
    else:
        still = jnp.zeros(2)
    mode = jnp.asarray(mode)
    base_t = jnp.where(mode == MODES.index("static"), still, hop_t)
    base_tp1 = jnp.where(mode == MODES.index("dynamic"), hop_tp1, base_t)
    return base_t, base_tp1


def turns(key: jax.Array, mode: jax.Array | int, n: int, static_base: str = "origin") -> tuple[jax.Array, jax.Array]:
    """The base's yaw at t and t+1 when the camera turns: a hop also turns the base by a uniform angle.

    The same rule as `bases`: static keeps one turn per room (drawn, or 0 at the origin), dynamic
    turns again between m_t and m_t+1.
    """
    k1, k2 = jax.random.split(key)
    turn_t = jax.random.uniform(k1, (n,), minval=-jnp.pi, maxval=jnp.pi)
    turn_tp1 = jax.random.uniform(k2, (n,), minval=-jnp.pi, maxval=jnp.pi)
    still = (
        jax.random.uniform(jax.random.fold_in(key, 1), (), minval=-jnp.pi, maxval=jnp.pi)
        if static_base == "room"
        else 0.0
    )
    mode = jnp.asarray(mode)
    turn_t = jnp.where(mode == MODES.index("static"), still, turn_t)
    return turn_t, jnp.where(mode == MODES.index("dynamic"), turn_tp1, turn_t)


def heights(key: jax.Array, mode: jax.Array | int, n: int, hop_z: float) -> tuple[jax.Array, jax.Array]:
    """A flying base's heights at t and t+1, uniform in [-hop_z, hop_z]: the rule of `bases` (static's at 0, the
    origin's)."""
    k1, k2 = jax.random.split(key)
    z_t = jax.random.uniform(k1, (n,), minval=-hop_z, maxval=hop_z)
    z_tp1 = jax.random.uniform(k2, (n,), minval=-hop_z, maxval=hop_z)
    mode = jnp.asarray(mode)
    z_t = jnp.where(mode == MODES.index("static"), 0.0, z_t)
    return z_t, jnp.where(mode == MODES.index("dynamic"), z_tp1, z_t)


def hops(key: jax.Array, mode: int, n: int, spec: Exploration) -> Moves:
    """A built-in mode's moves: motor states uniform in [-1, 1], the base by the mode's rule (`bases`, `turns`,
    `heights`)."""
    k_m, k_base = jax.random.split(key)
    m = jax.random.uniform(k_m, (2, n, spec.body.n_motors), minval=-1.0, maxval=1.0)
    base = jnp.stack(bases(k_base, mode, n, spec.static_base))
    turn = None
    if spec.body.turns:
        turn = jnp.stack(turns(jax.random.fold_in(k_base, 2), mode, n, spec.static_base))
        turn = turn if spec.turn_base else jnp.zeros_like(turn)
    if spec.hop_z > 0:
        z = jnp.stack(heights(jax.random.fold_in(k_base, 3), mode, n, spec.hop_z))
        base = jnp.concatenate([base, z[..., None]], -1)
    return Moves(m, base, turn)


for _index, _name in enumerate(MODES):
    register("exploration", _name)(functools.partial(hops, mode=_index))


def sense_moves(moves: Moves, env, spec: Exploration) -> Transitions:
    """The transitions of one room's moves: the body's sensor poses (MJX), what the world senses from them, the truth.

    With a turning camera, the base's turn rotates the arm's pose; with a flying base its height lifts the eye; with a
    warp the world is sensed at W(eye) (`mjx_space.warp`), the truth left as it is.
    """
    n = moves.m.shape[1]
    p, yaw, turn, eye = eye_of(moves, spec)
    s = world(spec.world).sense(env, eye, spec.resolution).reshape(2, n, -1)
    return Transitions(moves.m[0], s[0], moves.m[1], s[1], p[0], p[1], *moves.base, yaw[0], yaw[1], turn[0], turn[1])


def eye_of(moves: Moves, spec: Exploration) -> tuple[jax.Array, jax.Array, jax.Array, SensorPose]:
    """Where moves put the eye: (p egocentric, its yaw, the base's turn, the eye's pose in the room as the world senses
    it), each of the moves' leading dims."""
    body, m, base = spec.body, moves.m, moves.base
    if body.turns:
        pose = sensor_pose(m, jnp.zeros(2), body)
        p, yaw = pose[..., :2], pose[..., 2]
        turn = moves.turn
        c, s = jnp.cos(turn), jnp.sin(turn)
        eye = SensorPose(
            base[..., :2] + jnp.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], -1),
            None,
            turn + yaw,
        )
    else:
        p = sensor_position(m, jnp.zeros(2), body)
        yaw = turn = jnp.zeros(m.shape[:2])
        eye = SensorPose(p[..., :2] + base[..., :2], p[..., 2] if body.dim_p == 3 else None, None)
    if base.shape[-1] == 3:
        eye = eye._replace(z=(EYE_HEIGHT if eye.z is None else eye.z) + base[..., 2])
    if spec.warp:
        eye = eye._replace(xy=swirl(eye.xy, spec.warp))
    return p, yaw, turn, eye


def views(rooms, m: jax.Array, spec: Exploration) -> jax.Array:
    """What the eye sees at motor states m (N, n_motors), the base at the origin unturned, in each of rooms: uint8
    (n_rooms, N, dim_s). The pictures a static run at the origin gets at those motor states (the sensory autoencoder's
    evaluation)."""
    zero = jnp.zeros((1, m.shape[0], 3 if spec.hop_z > 0 else 2))
    eye = eye_of(Moves(m[None], zero, jnp.zeros(zero.shape[:2]) if spec.body.turns else None), spec)[3]
    eye = jax.tree.map(lambda x: x[0], eye)
    w = world(spec.world)
    one = lambda env: w.sense(env, eye, spec.resolution).reshape(m.shape[0], -1)  # noqa: E731
    return jax.vmap(one)(rooms) if w.batched(spec) else jax.lax.map(one, rooms)


def rooms_of(key: jax.Array, spec: Exploration) -> tuple[Any, jax.Array]:
    """A run's rooms (the world's environments, stacked) and the key of its motor draws and hops, from its data key."""
    k_rooms, k_explore = jax.random.split(key)
    if spec.room_seed:  # other rooms, the same motor draws and hops (k_explore)
        k_rooms = jax.random.fold_in(k_rooms, spec.room_seed)
    w = world(spec.world)
    return jax.vmap(lambda k: w.sample(k, spec))(jax.random.split(k_rooms, spec.n_rooms)), k_explore


def explore_room(key: jax.Array, env, spec: Exploration) -> Transitions:
    """The transitions of every mode of spec in one room, (n_modes, n_transitions, ...): each exploration's moves from
    the same key (so the built-in modes share their motor draws and hops), sensed together.

    An exploration is a function (key, n, spec) -> Moves registered by name (`plugins.register("exploration", NAME)`);
    nominal, static and dynamic are `hops` with their mode's rule.
    """
    moves = [get_component("exploration", name)(key, n=spec.n_transitions, spec=spec) for name in spec.modes]
    stacked = jax.tree.map(lambda *x: jnp.stack(x), *moves)
    return jax.vmap(lambda mv: sense_moves(mv, env, spec))(stacked)


def explore(
    key: jax.Array,
    n_rooms: int = 10,
    n_transitions: int = 10_000,
    modes=MODES,
    resolution: int = 16,
    static_base: str = "origin",
    style: Style = Style(),
    body: Body = DEFAULT,
    world: str = "room",
    turn_base: bool = True,
    hop_z: float = 0.0,
):
    """One run's data: the same n_rooms rooms and motor draws for every mode (names or indices).

    Returns (rooms, transitions) with transitions of shape (n_modes, n_rooms * n_transitions, ...);
    rooms are Ether fields for world "ether". Pure in key; jit-compiled (the `Exploration` is static).
    """
    spec = Exploration(
        n_rooms,
        n_transitions,
        check_explore_args(n_rooms, n_transitions, modes),
        resolution,
        static_base,
        style,
        body,
        world,
        bool(turn_base),
        float(hop_z),
    )
    return explore_program(key, check_spec(spec))


@functools.partial(jax.jit, static_argnames=("spec", "draw"))
def explore_program(key: jax.Array, spec: Exploration, draw: int = 0):
    """`explore` of a spec taken as valid (the training program's, from its Config); a `draw` other than 0 gives the
    same rooms with other motor draws and hops (a run's held-out transitions)."""
    rooms, k_explore = rooms_of(key, spec)
    if draw:
        k_explore = jax.random.fold_in(k_explore, draw)
    w = world(spec.world)
    room_keys = jax.random.split(k_explore, spec.n_rooms)
    one = functools.partial(explore_room, spec=spec)
    if w.batched(spec):
        data = jax.vmap(one)(room_keys, rooms)
    else:
        data = jax.lax.map(lambda kr: one(kr[0], kr[1]), (room_keys, rooms))
    return rooms, jax.tree.map(lambda x: jnp.swapaxes(x, 0, 1).reshape((x.shape[1], -1) + x.shape[3:]), data)


def check_explore_args(n_rooms: int, n_transitions: int, modes) -> tuple[int, ...]:
    """Validate exploration sizes and modes; return the mode indices."""
    check_positive_int("n_rooms", n_rooms)
    check_positive_int("n_transitions", n_transitions)
    return tuple(mode_name(m) for m in modes)


def check_spec(spec: Exploration) -> Exploration:
    """This spec, if every choice is one that exists (ValueError naming the first that is not)."""
    check_explore_args(spec.n_rooms, spec.n_transitions, spec.modes)
    check_positive_int("resolution", spec.resolution)
    if spec.static_base not in STATIC_BASES:
        raise ValueError(f"static_base: expected one of {STATIC_BASES}, got {spec.static_base!r}")
    if not isinstance(spec.style, Style):
        raise ValueError(f"style: expected a mjx_space.room.Style, got {spec.style!r}")
    if spec.world not in plugin_names("world"):
        raise ValueError(f"world: expected one of {plugin_names('world')}, got {spec.world!r}")
    if not isinstance(spec.body, Body):
        raise ValueError(f"body: expected a mjx_space.body.Body, got {spec.body!r}")
    if not 0.0 <= spec.hop_z < HOP_Z_MAX:
        raise ValueError(f"hop_z: expected metres in [0, {HOP_Z_MAX}), got {spec.hop_z!r}")
    if not isinstance(spec.room_seed, int) or spec.room_seed < 0:
        raise ValueError(f"room_seed: expected an integer >= 0, got {spec.room_seed!r}")
    return spec


SAMPLE_POINTS = 4096  # the motor sample's size (`motor_sample`)


def motor_grid(n: int = 7, n_motors: int = N_MOTORS) -> jax.Array:
    """The evaluation grid: n values per motor component in [-1, 1] (n^n_motors states, 2401 for 7 and 4) while that is
    at most MAX_GRID; beyond, QMC_POINTS scrambled Sobol' states in [-1, 1]^n_motors (seed 0: the same for every run).
    """
    n = check_positive_int("n", n)
    if n**n_motors > MAX_GRID:
        points = qmc.Sobol(n_motors, scramble=True, seed=0).random(QMC_POINTS)
        return jnp.asarray(2.0 * points - 1.0, jnp.float32)
    axis = jnp.linspace(-1.0, 1.0, n)
    return jnp.stack(jnp.meshgrid(*([axis] * n_motors), indexing="ij"), -1).reshape(-1, n_motors)


def motor_sample(n_motors: int = N_MOTORS, n: int = SAMPLE_POINTS) -> jax.Array:
    """n motor states drawn uniformly in [-1, 1]^n_motors (numpy seed 0: the same for every run): a continuous sample
    for the intrinsic-dimension estimators and the Jacobian of h. Independent draws, not Sobol' points: an evenly spread
    sample makes the nearest-neighbour estimators overestimate (TwoNN gives 2.95 for a plane, 4.29 for a ball on 4,096
    scrambled Sobol' points; 1.98 and 2.82 on these; `tests/test_intrinsic.py`)."""
    points = np.random.default_rng(0).uniform(-1.0, 1.0, (n, n_motors))
    return jnp.asarray(points, jnp.float32)


def grid_positions(n: int = 7, body: Body = DEFAULT) -> tuple[jax.Array, jax.Array]:
    """The evaluation grid and its sensor positions, base at the origin ((x, y), or (x, y, z) for a body in 3-D)."""
    m = motor_grid(n, body.n_motors)
    return m, sensor_position(m, jnp.zeros(2), body)


def grid_poses(n: int = 7, body: Body = DEFAULT) -> tuple[jax.Array, jax.Array]:
    """The evaluation grid and its sensor poses (x, y, yaw), base at the origin."""
    m = motor_grid(n, body.n_motors)
    return m, sensor_pose(m, jnp.zeros(2), body)

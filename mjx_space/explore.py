"""Exploration: the three modes of the paper, the transitions they produce, and the evaluation grid."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
from flax import struct

from mjx_space.body import N_MOTORS, sensor_position
from mjx_space.camera import render
from mjx_space.checks import check_positive_int
from mjx_space.room import Room, sample_room

MODES = ("nominal", "static", "dynamic")
HOP = 1.5  # base hops uniform in [-HOP, HOP]^2: the arm's reach


def mode_index(mode: str | int) -> int:
    """The index of an exploration mode, by name or index; ValueError for anything else."""
    if isinstance(mode, str) and mode in MODES:
        return MODES.index(mode)
    if isinstance(mode, int) and not isinstance(mode, bool) and 0 <= mode < len(MODES):
        return mode
    raise ValueError(f"mode: expected one of {MODES} (or 0..{len(MODES) - 1}), got {mode!r}")


@struct.dataclass
class Transitions:
    """Sensorimotor transitions (m_t, s_t, m_t+1, s_t+1) and, for evaluation only, the truth.

    Sensations s are uint8 images flattened to R*R*3 values (the network scales them to [-1, 1]);
    p are the sensor's egocentric positions (relative to the base at that time step).
    """

    m_t: jax.Array  # (N, 4)
    s_t: jax.Array  # (N, 768) uint8
    m_tp1: jax.Array  # (N, 4)
    s_tp1: jax.Array  # (N, 768) uint8
    p_t: jax.Array  # (N, 2) egocentric
    p_tp1: jax.Array  # (N, 2) egocentric
    base_t: jax.Array  # (N, 2) world
    base_tp1: jax.Array  # (N, 2) world


def bases(key: jax.Array, mode: jax.Array | int, n: int) -> tuple[jax.Array, jax.Array]:
    """Base positions at t and t+1 for n transitions: the defining rule of each mode.

    nominal: one hop, then both motor states from there; static: the base stays at the origin;
    dynamic: an independent hop between m_t and m_t+1. `mode` may be traced (modes vmap).
    """
    k1, k2 = jax.random.split(key)
    hop_t = jax.random.uniform(k1, (n, 2), minval=-HOP, maxval=HOP)
    hop_tp1 = jax.random.uniform(k2, (n, 2), minval=-HOP, maxval=HOP)
    mode = jnp.asarray(mode)
    base_t = jnp.where(mode == MODES.index("static"), 0.0, hop_t)
    base_tp1 = jnp.where(mode == MODES.index("dynamic"), hop_tp1, base_t)
    return base_t, base_tp1


def explore_room(key: jax.Array, room: Room, mode: jax.Array | int, n_transitions: int, resolution: int = 16) -> Transitions:
    """n_transitions random transitions in one room under one mode (same key: same m and hops)."""
    k_m, k_base = jax.random.split(key)
    m = jax.random.uniform(k_m, (2, n_transitions, N_MOTORS), minval=-1.0, maxval=1.0)
    base_t, base_tp1 = bases(k_base, mode, n_transitions)
    base = jnp.stack([base_t, base_tp1])
    p = sensor_position(m, jnp.zeros(2))
    s = render(room, p + base, resolution=resolution).reshape(2, n_transitions, -1)
    return Transitions(m[0], s[0], m[1], s[1], p[0], p[1], base_t, base_tp1)


def explore(key: jax.Array, n_rooms: int = 10, n_transitions: int = 10_000, modes=MODES, resolution: int = 16):
    """One run's data: the same n_rooms rooms and motor draws for every mode (names or indices).

    Returns (rooms, transitions) with transitions of shape (n_modes, n_rooms * n_transitions, ...).
    Pure in key; jit-compiled (sizes and modes are static).
    """
    modes = check_explore_args(n_rooms, n_transitions, modes)
    check_positive_int("resolution", resolution)
    return _explore(key, n_rooms, n_transitions, modes, resolution)


@functools.partial(jax.jit, static_argnames=("n_rooms", "n_transitions", "modes", "resolution"))
def _explore(key, n_rooms, n_transitions, modes, resolution):
    k_rooms, k_explore = jax.random.split(key)
    rooms = jax.vmap(sample_room)(jax.random.split(k_rooms, n_rooms))
    room_keys = jax.random.split(k_explore, n_rooms)
    per_room = jax.vmap(explore_room, in_axes=(0, 0, None, None, None))
    per_mode = jax.vmap(per_room, in_axes=(None, None, 0, None, None))
    data = per_mode(room_keys, rooms, jnp.asarray(modes), n_transitions, resolution)
    return rooms, jax.tree.map(lambda x: x.reshape((x.shape[0], -1) + x.shape[3:]), data)


def check_explore_args(n_rooms: int, n_transitions: int, modes) -> tuple[int, ...]:
    """Validate exploration sizes and modes; return the mode indices."""
    check_positive_int("n_rooms", n_rooms)
    check_positive_int("n_transitions", n_transitions)
    return tuple(mode_index(m) for m in modes)


def motor_grid(n: int = 7) -> jax.Array:
    """The evaluation grid: n values per motor component in [-1, 1], n^4 states (2401 for n = 7)."""
    n = check_positive_int("n", n)
    axis = jnp.linspace(-1.0, 1.0, n)
    return jnp.stack(jnp.meshgrid(*([axis] * N_MOTORS), indexing="ij"), -1).reshape(-1, N_MOTORS)


def grid_positions(n: int = 7) -> tuple[jax.Array, jax.Array]:
    """The evaluation grid and its sensor positions, base at the origin."""
    m = motor_grid(n)
    return m, sensor_position(m, jnp.zeros(2))

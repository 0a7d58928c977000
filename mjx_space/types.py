"""The extension types, in one module: what a plugin's network, exploration, world and measure receive and give.

A plugin imports from here and registers with `mjx_space.plugins.register` (`examples/template.py`); the pipeline
reads the same types, so that a type checker checks a plugin against what runs it. This module imports only the leaf
modules of data (`choices`, `scene`, `motors`, `room`'s `Style`), as optax keeps its interfaces apart from its
transformations; the registry's typed `register` names these types for mypy.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any, NamedTuple, Protocol

import flax.linen as nn
import jax
from flax import struct

from mjx_space.choices import MODES
from mjx_space.motors import DEFAULT, REACH, Body
from mjx_space.room import Style
from mjx_space.scene import SensorPose

__all__ = [
    "HOP",
    "Apply",
    "Batch",
    "Body",
    "Exploration",
    "ExplorationFn",
    "MeasureFn",
    "Moves",
    "Network",
    "NetworkBase",
    "NetworkModule",
    "Objective",
    "SampleFn",
    "SenseFn",
    "SensorPose",
    "Style",
    "World",
]

HOP = REACH  # metres: base hops uniform in [-HOP, HOP]^2, the arm's reach; an exploration's base stays within it


@dataclasses.dataclass(frozen=True)
class Exploration:
    """How a run explores, as one frozen, hashable spec (a static argument of the compiled program).

    `Exploration.of(cfg)` takes a validated Config's choices as they are; `explore.explore` checks a spec built by hand.
    """

    n_rooms: int = 10
    n_transitions: int = 10_000
    modes: tuple[str, ...] = MODES
    resolution: int = 16
    static_base: str = "origin"
    style: Style = Style()
    body: Body = DEFAULT
    world: str = "room"
    turn_base: bool = True
    hop_z: float = 0.0
    room_seed: int = 0
    warp: float = 0.0

    @classmethod
    def of(cls, cfg: Any) -> Exploration:
        """The exploration of a (validated) Config."""
        return cls(
            cfg.n_rooms,
            cfg.n_transitions,
            tuple(cfg.modes),
            cfg.resolution,
            cfg.static_base,
            Style.of(cfg),
            Body.of(cfg),
            cfg.world,
            bool(cfg.turn_base),
            float(cfg.hop_z),
            int(cfg.room_seed),
            float(cfg.warp),
        )


@struct.dataclass
class Moves:
    """What an exploration decides for n transitions in one room: the motor states and the base, at t and t+1.

    m (2, n, n_motors) in [-1, 1]; base (2, n, 2) world (x, y), (2, n, 3) with the flying base's height
    when the spec's hop_z > 0; turn (2, n) the base's yaw when the camera turns (else None).
    """

    m: jax.Array
    base: jax.Array
    turn: jax.Array | None = None


class MeasureFn(Protocol):
    """A measure: h on the evaluation grid (n, dim_h), the sensor's positions there (n, dim_p) and the grid's motor
    states (n, n_motors) -> {name: scalar}, each name a number recorded per run."""

    def __call__(self, h: jax.Array, p: jax.Array, grid_m: jax.Array, /) -> Mapping[str, jax.Array]: ...


class ExplorationFn(Protocol):
    """An exploration: a PRNG key, n transitions and the run's `Exploration` -> the `Moves` of one room (the pipeline
    passes n and spec by name)."""

    def __call__(self, key: jax.Array, /, n: int, spec: Exploration) -> Moves: ...


class NetworkModule(Protocol):
    """What a `Network`'s make gives: a Flax module with `encode(m) -> h` and `__call__(m_t, s_t, m_tp1) -> s_t+1`."""

    def init(self, rngs: Any, *args: Any, **kwargs: Any) -> Any: ...

    def apply(self, variables: Any, *args: Any, **kwargs: Any) -> Any: ...

    def encode(self, m: jax.Array, /) -> jax.Array: ...

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array, /) -> jax.Array: ...


class SampleFn(Protocol):
    """A world's sample: a PRNG key and the run's `Exploration` -> one room's environment (a pytree)."""

    def __call__(self, key: jax.Array, spec: Exploration, /) -> Any: ...


class SenseFn(Protocol):
    """A world's sense: an environment, a `SensorPose` (leading dims L) and the resolution R -> uint8 (*L, R, R, C)."""

    def __call__(self, env: Any, pose: SensorPose, resolution: int, /) -> jax.Array: ...


class NetworkBase(nn.Module):
    """A documented base for a plugin's network (`examples/template.py`): override `encode` and `__call__`.

    encode(m) -> h: motor states (N, n_motors) in [-1, 1] -> the motor representation (N, dim_h), read by the metric;
    __call__(m_t, s_t, m_tp1) -> the prediction of s_t+1 (N, dim_s), sensations scaled to [-1, 1]. N is the batch's size
    in training and the evaluation grid's in the metric; both are checked before a sweep runs (`mjx_space.precheck`).
    """

    def encode(self, m: jax.Array) -> jax.Array:
        """m (N, n_motors) -> h (N, dim_h)."""
        raise NotImplementedError(f"{type(self).__name__}.encode: a network must say how it encodes m")

    def __call__(self, m_t: jax.Array, s_t: jax.Array, m_tp1: jax.Array) -> jax.Array:
        """(m_t, s_t, m_t+1) -> the prediction of s_t+1 (N, dim_s)."""
        raise NotImplementedError(f"{type(self).__name__}: a network must say how it predicts s_t+1")


class Network(NamedTuple):
    """The network extension point, registered by name (`plugins.register("network", NAME)`), picked by `network`.

    make(cfg, body, dim_s, precision) -> a Flax module with `encode(m) -> h` ((N, n_motors) -> (N, cfg.dim_h)) and
    `__call__(m_t, s_t, m_tp1) -> prediction of s_t+1` ((N, dim_s), sensations scaled to [-1, 1]); precision is
    "float32" or "bfloat16" (the evaluation asks for float32). loss(prediction, s_tp1) -> scalar replaces the mean
    squared error; weights_on_h(params, dim_h) -> (w_t, w_tp1), where the network has them, gives the spectra of the
    weights that read h (`spectra.png`)."""

    make: Callable[[Any, Body, int, str], NetworkModule]
    loss: Callable[[jax.Array, jax.Array], jax.Array] | None = None
    weights_on_h: Callable[[Any, int], tuple[jax.Array, jax.Array]] | None = None


class World(NamedTuple):
    """A world: how to sample one room's environment and what a sensor senses in it, registered by name.

    sample(key, spec) -> env, pure in key (spec: the run's `Exploration`); sense(env, pose, resolution) -> uint8 (*L, R,
    R, channels) for a SensorPose of leading dims L (a run asks for (2, n)); channels: the values per pixel (dim_s =
    channels * R^2, the network's sensation); batched(spec): whether rooms may be vmapped (False: they are made one
    after the other, with lax.map)."""

    sample: SampleFn
    sense: SenseFn
    channels: int = 3
    batched: Callable[[Any], bool] = lambda spec: True

    def dim_s(self, resolution: int) -> int:
        """A sensation's values: channels x resolution^2."""
        return self.channels * resolution**2


class Batch(NamedTuple):
    """One batch a run trains on: motor states (N, n_motors) and sensations scaled to [-1, 1] (N, dim_s), at t and
    t+1."""

    m_t: jax.Array
    s_t: jax.Array
    m_tp1: jax.Array
    s_tp1: jax.Array


class Apply(NamedTuple):
    """What an objective's loss may call, bound to the parameters being trained: the network's prediction
    predict(m_t, s_t, m_tp1) -> s_t+1, its encode(m) -> h, the objective's head(h) (None without one), and
    error(prediction, target) -> scalar (the network's loss, else the mean squared error)."""

    predict: Callable[[jax.Array, jax.Array, jax.Array], jax.Array]
    encode: Callable[[jax.Array], jax.Array]
    head: Callable[[jax.Array], jax.Array] | None
    error: Callable[[jax.Array, jax.Array], jax.Array]


class Objective(NamedTuple):
    """What a run trains its network to do, registered by name (`plugins.register("objective", NAME)`), picked by
    `objective`: the hook of the controls, which change the data or the objective and keep the network, the motor
    draws, the initial weights and h = encode(m) as the metric reads it.

    loss(apply, batch) -> scalar, minimised by Adam over the network's parameters and the head's (an `Apply`, a
    `Batch`); None: no training at all, the run's start(key) is evaluated as it is (the losses recorded are the
    prediction's on each epoch's first batch). prepare(key, data, n_rooms) -> data: applied once to one mode's
    transitions (`explore.Transitions`, the rooms in blocks of n_transitions) before training, pure in key.
    head(cfg, body, dim_s, precision) -> a Flax module on h (N, dim_h), trained beside the network and drawn from a
    key of its own, so that the network's initial weights stay those of the paired run. doc: its line in
    `python -m mjx_space.plugins`. reads: what h is a function of, "m" (the network's encode(m), the default) or "s"
    (the head's `encode` of a sensation: the head is drawn on (1, dim_s), and the evaluation reads h from the grid's
    poses seen in each of the run's rooms, pooled, and `train.SENSED` recorded beside D0, `train.make_evaluate`).
    trains_on_h: which of the predictor's first-layer weights on h its loss trains, of ("t", "tp1") (on h_t, h_t+1):
    their spectra are recorded for those alone (weights it never trains would show their initial values)."""

    loss: Callable[[Apply, Batch], jax.Array] | None
    prepare: Callable[[jax.Array, Any, int], Any] | None = None
    head: Callable[[Any, Body, int, str], nn.Module] | None = None
    doc: str = ""
    reads: str = "m"
    trains_on_h: tuple[str, ...] = ("t", "tp1")

"""Experiment configuration: a frozen pydantic model, loaded from YAML (and `--set KEY=VALUE`) and validated.

This module imports no JAX, and of the package only the leaf `choices` and the plugin registry (which imports no JAX
either): a config is validated where JAX is not installed. `make_config` imports a config's `plugins` before it
validates the rest, so that the names they register are valid in it; whether the chosen components fit together at
the run's sizes (the schedule's worlds among them) is the pre-run check's job (`mjx_space.precheck`).
"""

from __future__ import annotations

import typing
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, field_validator, model_validator

from mjx_space.choices import (  # noqa: F401  (the choices and ConfigError: this module's API too)
    ACTIVATIONS,
    ARMS,
    CAMERA_YAWS,
    ENCODER_HIDDEN,
    HOP_Z_MAX,
    INITS,
    LIFT_MAX,
    LOOKS,
    MAX_GRID,
    MODES,
    MOTOR_INPUTS,
    OBJECTS,
    PRECISION_CHOICES,
    PRECISIONS,
    PREDICTOR_HIDDEN,
    QMC_POINTS,
    SHADINGS,
    STATIC_BASES,
    WARP_MAX,
    WORLD_KEYS,
    WORLDS,
    ConfigError,
)
from mjx_space.plugins import PluginError
from mjx_space.plugins import known as plugin_known
from mjx_space.plugins import load as load_plugin
from mjx_space.plugins import names as plugin_names


class _Conflict(ValueError):
    """A rule between keys broken: the key it is reported under, and why."""

    def __init__(self, key: str, why: str):
        super().__init__(why)
        self.key = key


def _tuple(value: Any) -> Any:
    return tuple(value) if isinstance(value, list) else value


def _number(value: Any) -> Any:
    """YAML 1.1 reads 1e-3 (no dot) as a string: take it as the number it is."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


Number = Annotated[float, BeforeValidator(_number)]


def _int(low: int, help_: str, default: int, high: int | None = None):
    return Field(default, ge=low, le=high, description=help_)


class BodyFile(BaseModel):
    """A body from an MJCF file (`body: {mjcf: FILE, sensor: SITE_OR_BODY, joints: [NAME, ...]}`): motors.MjcfBody."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    mjcf: str = Field(
        description="the MJCF file (relative to the working directory), or package:PKG/PATH inside an installed package"
    )
    sensor: str = Field(description="the site or body that carries the sensor")
    joints: Annotated[tuple[str, ...], BeforeValidator(_tuple)] = Field(
        min_length=1, description="the hinge or slide joints the motors drive"
    )
    ranges: Annotated[
        tuple[Annotated[tuple[Number, Number], BeforeValidator(_tuple)], ...] | None, BeforeValidator(_tuple)
    ] = Field(None, description="one [low, high] per joint, overriding the file's ranges")
    height: Number = Field(0.0, description="metres: the model's world frame above the floor")


def _items(value: Any) -> Any:
    """A phase's `set:` mapping as sorted (key, value) pairs (hashable: a Config is a cache key)."""
    return tuple(sorted((str(k), v) for k, v in value.items())) if isinstance(value, dict) else value


class Phase(BaseModel):
    """One phase of a world schedule: its epochs, the world keys it changes from the config's (none: the config's own
    world), and whether Adam starts over at its first epoch (its moments and its learning-rate schedule, which then
    decays from lr to lr x lr_final_ratio over the phase's epochs)."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    epochs: int = Field(ge=1, description="an integer >= 1 (the phase's epochs)")
    set: Annotated[tuple[tuple[str, str | int | float | bool], ...], BeforeValidator(_items)] = Field(
        (), description=f"a mapping of world keys changed in this phase ({', '.join(WORLD_KEYS)}) to their values"
    )
    restart_lr: bool = Field(
        False, description="true or false (Adam and its learning-rate schedule start over at this phase)"
    )


def _known(kind: str, chosen: tuple[str, ...]) -> None:
    """ValueError naming the first of `chosen` that no built-in or plugin registers as a `kind`."""
    for name in chosen:
        if not plugin_known(kind, name):
            raise ValueError(
                f"no {kind} named '{name}' (registered: {', '.join(plugin_names(kind)) or 'none'}; "
                "a plugin registers more)"
            )


def motor_count(d: dict[str, Any]) -> int:
    """The motor state's dimension of a Config's keys (as motors.Body.n_motors): joints, wrist, lift, distractors."""
    body = d.get("body")
    if body is not None:
        joints = body.joints if isinstance(body, BodyFile) else body.get("joints", ())
        return len(joints) + d.get("n_distractors", 1)
    return (
        d.get("n_joints", 3) + (d.get("camera_yaw") == "motor") + (d.get("lift", 0.0) > 0) + d.get("n_distractors", 1)
    )


class Config(BaseModel):
    """One experiment. Defaults are the experiment the paper ran (docs/reference.md), with products in the precision
    that is faster on the machine (docs/precision.md)."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    plugins: Annotated[tuple[str, ...], BeforeValidator(_tuple)] = Field(
        (), description="a list of Python files (.py) or module names that register components (docs/extending.md)"
    )
    n_runs: int = _int(1, "an integer >= 1 (independent runs)", 30)
    n_rooms: int = _int(1, "an integer >= 1 (rooms per run)", 10)
    n_transitions: int = _int(1, "an integer >= 1 (transitions per room)", 10_000)
    n_heldout: int = _int(
        0,
        "an integer >= 0 (transitions per room held out of training, in the same rooms: their loss is heldout_loss)",
        0,
    )
    n_epochs: int = _int(1, "an integer >= 1", 50)
    batch_size: int = _int(1, "an integer >= 1, at most n_rooms * n_transitions", 128)
    lr: Number = Field(3e-3, gt=0, description="a number > 0 (Adam's initial learning rate)")
    lr_final_ratio: Number = Field(
        1e-2, gt=0, le=1, description="a number in (0, 1] (the rate after n_epochs, relative to lr)"
    )
    dim_h: int = _int(1, "an integer >= 1 (dimension of the motor representation h)", 3)
    encoder_hidden: Annotated[tuple[Annotated[int, Field(ge=1)], ...], BeforeValidator(_tuple)] = Field(
        ENCODER_HIDDEN,
        min_length=1,
        description="a non-empty list of integers >= 1 (the encoder's hidden widths, m -> h)",
    )
    predictor_hidden: Annotated[tuple[Annotated[int, Field(ge=1)], ...], BeforeValidator(_tuple)] = Field(
        PREDICTOR_HIDDEN,
        min_length=1,
        description="a non-empty list of integers >= 1 (the predictor's hidden widths, (h_t, h_t+1, s_t) -> s_t+1)",
    )
    activation: Literal[ACTIVATIONS] = Field("selu", description="one of selu, relu")
    precision: Literal[PRECISION_CHOICES] = Field(
        "auto",
        description=(
            "one of auto, float32, bfloat16 (auto: bfloat16 on CPUs with AMX and on GPUs, float32 on other CPUs)"
        ),
    )
    init: Literal[INITS] = Field(
        "torch",
        description=(
            "one of torch, lecun (torch: uniform weights and biases as PyTorch's nn.Linear; lecun: Flax's default)"
        ),
    )
    motor_input: Literal[MOTOR_INPUTS] = Field(
        "reference",
        description=(
            "one of reference, paper, unwrapped, cos_sin "
            "(reference: the 5-D vector with the wrist's reading; paper: m, 4-D)"
        ),
    )
    static_base: Literal[STATIC_BASES] = Field(
        "origin", description="one of origin, room (static mode's base: the origin for every room, or one hop per room)"
    )
    look: Literal[LOOKS] = Field(
        "reference",
        description=(
            "one of reference, plain, checker (floor and walls: colours drawn per room over the "
            "reference's brightness ranges; the earlier pale floor and dark walls; jittered checkers)"
        ),
    )
    texture_detail: Number = Field(
        1.0,
        ge=0,
        le=4,
        description=(
            "a number in [0, 4] (world-fixed fine detail on floor and walls, relative to the reference's; 0: none)"
        ),
    )
    shading: Literal[SHADINGS] = Field(
        "reference",
        description=(
            "one of reference, phong (reference: direct light x 0.8 in shadow, view-independent specular; "
            "phong: only ambient in shadow, Blinn-Phong specular)"
        ),
    )
    objects: Literal[OBJECTS] = Field(
        "balanced",
        description=(
            "one of balanced, replacement (the 16 objects' shapes: three or four of each kind, "
            "or each drawn uniformly with replacement as the reference does)"
        ),
    )
    n_joints: int = _int(1, "an integer in 1..8 (arm segments, each 1.5 m / n_joints)", 3, high=8)
    n_distractors: int = _int(0, "an integer in 0..8 (motor components that change nothing)", 1, high=8)
    camera_yaw: Literal[CAMERA_YAWS] = Field(
        "fixed",
        description=(
            "one of fixed, motor (fixed: a wrist compensates the arm's turn; motor: one more motor turns the camera)"
        ),
    )
    arm: Literal[ARMS] = Field(
        "planar",
        description=(
            "one of planar, vertical (planar: hinges about the vertical at 1.6 m; vertical: a yaw shoulder "
            "and pitch joints, the sensor moving in 3-D)"
        ),
    )
    lift: Number = Field(
        0.0,
        ge=0,
        lt=LIFT_MAX,
        description=(
            f"metres in [0, {LIFT_MAX}) (planar arm: one more motor slides the "
            "sensor vertically by lift x m_lift; 0: no lift)"
        ),
    )
    hop_z: Number = Field(
        0.0,
        ge=0,
        lt=HOP_Z_MAX,
        description=(
            f"metres in [0, {HOP_Z_MAX}) (a flying base: hops also move the base "
            "vertically, uniform in [-hop_z, hop_z]; 0: on the floor)"
        ),
    )
    body: BodyFile | None = Field(
        None,
        description=(
            "a mapping {mjcf: FILE, sensor: SITE_OR_BODY, joints: [NAME, ...]} with optional "
            "ranges: [[LOW, HIGH], ...] and height: METRES (a body from an MJCF file), or null"
        ),
    )
    turn_base: bool = Field(
        True, description="true or false (with camera_yaw motor: whether a hop also turns the base)"
    )
    room_seed: int = _int(
        0,
        "an integer >= 0 (0: each run's own rooms; k >= 1: new rooms, objects, colours and layout, with "
        "the same motor draws, hops, shuffles and initial weights, so that two worlds pair run by run)",
        0,
    )
    world: str = Field(
        "room",
        description=(
            "room, ether or a registered world (room: rendered rooms; ether: a smooth random sensory field per "
            "room, no pictures)"
        ),
    )
    warp: Number = Field(
        0.0,
        ge=0,
        le=WARP_MAX,
        description=(
            f"radians in [0, {WARP_MAX}] (the sensor senses at W(x): the room turned about its centre by this angle "
            "there, less towards the walls; 0: no warp; docs/controls.md)"
        ),
    )
    network: str = Field(
        "predictor", description="predictor or a registered network (the model that learns h and predicts s_t+1)"
    )
    objective: str = Field(
        "predict",
        description=(
            "predict or a registered objective (what the network is trained for: predict, the paper's; the controls "
            "untrained, shuffled, motor_autoencoder, no_context, sensory_autoencoder: docs/controls.md)"
        ),
    )
    modes: Annotated[tuple[str, ...], BeforeValidator(_tuple)] = Field(
        MODES,
        min_length=1,
        description=f"a non-empty list of distinct explorations: {', '.join(MODES)} or registered ones",
    )
    measures: Annotated[tuple[str, ...], BeforeValidator(_tuple)] = Field(
        (), description="a list of registered measures of h, recorded per run beside D0 and D10"
    )
    resolution: int = _int(1, "an integer in 1..64 (image side in pixels)", 16, high=64)
    grid_n: int = Field(
        7,
        ge=2,
        validate_default=True,
        description=(
            "an integer >= 2 (values per motor component on the evaluation "
            f"grid while grid_n ** n_motors <= {MAX_GRID:,}; beyond, {QMC_POINTS:,} quasi-random states)"
        ),
    )
    n_alphas: int = _int(2, "an integer >= 2 (points of the D(alpha) profile over [0, 10])", 21)
    noise_motor: Number = Field(
        0.0, ge=0, description="a number >= 0 (std of Gaussian noise on the motor states the network is given)"
    )
    noise_sensor: Number = Field(
        0.0, ge=0, description="a number >= 0 (std of Gaussian noise on the scaled sensations the network is given)"
    )
    chunk_epochs: int = _int(1, "an integer >= 1 (epochs between progress updates and checkpoints)", 5)
    schedule: Annotated[tuple[Phase, ...], BeforeValidator(_tuple)] = Field(
        (),
        description=(
            "a list of phases {epochs: N, set: {WORLD_KEY: VALUE}, restart_lr: BOOL} whose epochs add up to "
            f"n_epochs (a world that changes during training; world keys: {', '.join(WORLD_KEYS)}), or []"
        ),
    )
    runs_per_step: int = _int(
        0, "an integer >= 0 (runs trained together, a multiple of the device count; 0: one per device)", 0
    )

    @field_validator("modes")
    @classmethod
    def _distinct(cls, modes: tuple[str, ...]) -> tuple[str, ...]:
        if len(set(modes)) != len(modes):
            raise ValueError("modes repeat")
        _known("exploration", modes)
        return modes

    @field_validator("network")
    @classmethod
    def _network(cls, network: str) -> str:
        _known("network", (network,))
        return network

    @field_validator("objective")
    @classmethod
    def _objective(cls, objective: str) -> str:
        _known("objective", (objective,))
        return objective

    @field_validator("measures")
    @classmethod
    def _measures(cls, measures: tuple[str, ...]) -> tuple[str, ...]:
        if len(set(measures)) != len(measures):
            raise ValueError("measures repeat")
        _known("measure", measures)
        return measures

    @field_validator("world")
    @classmethod
    def _world(cls, world: str) -> str:
        _known("world", (world,))
        return world

    @field_validator("body")
    @classmethod
    def _ranges(cls, body: BodyFile | None) -> BodyFile | None:
        if body is not None and body.ranges is not None:
            if len(body.ranges) != len(body.joints):
                raise ValueError(f"{len(body.ranges)} ranges for {len(body.joints)} joints")
            if any(lo >= hi for lo, hi in body.ranges):
                raise ValueError("a range's low is not below its high")
        return body

    @field_validator("schedule")
    @classmethod
    def _world_keys(cls, schedule: tuple[Phase, ...]) -> tuple[Phase, ...]:
        for i, ph in enumerate(schedule):
            if bad := [k for k, _ in ph.set if k not in WORLD_KEYS]:
                raise ValueError(f"phase {i + 1} sets '{bad[0]}', not a world key ({', '.join(WORLD_KEYS)})")
        return schedule

    @model_validator(mode="after")
    def _fits(self) -> Config:
        """The rules between keys, once every key is valid alone (so that no rule depends on the fields' order)."""
        if self.batch_size > self.n_rooms * self.n_transitions:
            raise _Conflict("batch_size", "batch larger than the data")
        if 0 < self.n_rooms * self.n_heldout < self.batch_size:
            raise _Conflict("n_heldout", "the held-out transitions are fewer than one batch")
        if self.arm != "planar" and self.camera_yaw == "motor":
            raise _Conflict("arm", "camera_yaw motor turns the planar arm's camera only")
        if self.lift > 0 and self.arm != "planar":
            raise _Conflict("lift", "a lift only on the planar arm")
        if self.body is not None and (self.arm != "planar" or self.lift > 0 or self.camera_yaw != "fixed"):
            raise _Conflict("body", "a body from a file takes neither arm, lift nor camera_yaw motor")
        if self.world == "ether" and (self.arm != "planar" or self.lift > 0 or self.hop_z > 0 or self.body is not None):
            raise _Conflict("world", "the ether is a field over (x, y): a sensor that moves in 3-D needs world room")
        total = sum(ph.epochs for ph in self.schedule)
        if self.schedule and total != self.n_epochs:
            raise _Conflict("schedule", f"its phases' epochs add up to {total}, not n_epochs {self.n_epochs}")
        return self

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for results.json)."""
        d = self.model_dump()
        d["modes"] = list(self.modes)
        d["encoder_hidden"], d["predictor_hidden"] = list(self.encoder_hidden), list(self.predictor_hidden)
        d["schedule"] = [{**ph, "set": dict(ph["set"])} for ph in d["schedule"]]
        return d

    def replace(self, **changes: Any) -> Config:
        """A validated copy with some keys changed."""
        return make_config({**self.to_dict(), **changes})

    def phases(self) -> list[tuple[int, Config, bool]]:
        """The schedule as (first epoch, the phase's config, whether Adam starts over), or [(0, self, False)] without
        one.

        A phase's config is this one with the phase's world keys and no schedule; where Adam starts over, its n_epochs
        is the phase's (its learning rate decays over the phase)."""
        if not self.schedule:
            return [(0, self, False)]
        out, start = [], 0
        for i, ph in enumerate(self.schedule):
            try:
                cfg = make_config(
                    {
                        **self.to_dict(),
                        "schedule": [],
                        **dict(ph.set),
                        **({"n_epochs": ph.epochs} if ph.restart_lr else {}),
                    },
                    where=f"schedule: phase {i + 1}",
                )
            except ConfigError as e:
                raise ConfigError(str(e).replace("key '", "set: key '", 1)) from None
            out.append((start, cfg, ph.restart_lr and i > 0))
            start += ph.epochs
        return out


CHOICES = {
    name: typing.get_args(f.annotation)
    for name, f in Config.model_fields.items()
    if typing.get_origin(f.annotation) is Literal
}


def make_config(
    overrides: dict[str, Any],
    where: str = "config",
    set_keys: frozenset[str] = frozenset(),
    lines: dict[str, str] | None = None,
) -> Config:
    """A validated Config from a mapping of overrides; ConfigError names the offending key.

    Keys in set_keys came from the command line and are reported as `--set` instead of `where`; a key in lines is
    reported at its entry there (its file and line).
    """
    lines = lines or {}
    if not isinstance(overrides, dict):
        raise ConfigError(f"{where}: expected a mapping of keys to values, got {type(overrides).__name__}")
    plugins = overrides.get("plugins", ())
    if isinstance(plugins, list | tuple) and all(isinstance(x, str) for x in plugins):
        try:  # before the schema, so that the names they register are valid in it
            for plugin in plugins:
                load_plugin(plugin)
        except PluginError as e:
            raise ConfigError(f"{'--set' if 'plugins' in set_keys else lines.get('plugins', where)}: {e}") from None
    try:
        cfg = Config(**overrides)
    except ValidationError as e:
        raise _config_error(e.errors()[0], overrides, where, set_keys, lines) from None
    if cfg.schedule:
        try:
            cfg.phases()
        except ConfigError as e:
            raise ConfigError(f"{where}: {e}") from None
    return cfg


def _config_error(
    err: Any, overrides: dict[str, Any], where: str, set_keys: frozenset[str], lines: dict[str, str]
) -> ConfigError:
    """A pydantic error as the one line a user reads: the key, what it accepts, what it got and why not."""
    conflict = (err.get("ctx") or {}).get("error")
    key = conflict.key if isinstance(conflict, _Conflict) else str(err["loc"][0]) if err["loc"] else "?"
    at = "--set" if key in set_keys else lines.get(key, where)
    if err["type"] == "extra_forbidden" and key == "schedule" and len(err["loc"]) == 3:
        return ConfigError(
            f"{at}: unknown key 'schedule[{err['loc'][1]}].{err['loc'][2]}' (accepted: {', '.join(Phase.model_fields)})"
        )
    if err["type"] == "extra_forbidden" and len(err["loc"]) == 2 and key == "body":
        return ConfigError(f"{at}: unknown key 'body.{err['loc'][1]}' (accepted: {', '.join(BodyFile.model_fields)})")
    if err["type"] == "extra_forbidden":
        return ConfigError(f"{at}: unknown key '{key}' (accepted: {', '.join(sorted(Config.model_fields))})")
    help_ = Config.model_fields[key].description if key in Config.model_fields else err["msg"]
    got = overrides.get(key, Config.model_fields[key].default if key in Config.model_fields else None)
    why = f" ({err['msg'].removeprefix('Value error, ')})" if err["type"] == "value_error" else ""
    if len(err["loc"]) > 1:
        why = f" ({'.'.join(str(x) for x in err['loc'])}: {err['msg']})"
    return ConfigError(f"{at}: key '{key}' must be {help_}, got {got!r}{why}")


def upgrade_recorded(config: dict[str, Any]) -> dict[str, Any]:
    """A config recorded by an earlier version (a results.json), in today's keys, meaning what it ran.

    Before the reference look, `textures` named the look ("reference" is today's `look: plain`),
    with no fine detail and Phong shading; before `static_base` existed, static's base was the origin.
    """
    config = dict(config)
    if "look" not in config:
        textures = config.pop("textures", "reference")
        config.update(look="plain" if textures == "reference" else textures, texture_detail=0.0, shading="phong")
    config.setdefault("static_base", "origin")
    return config


def recorded_config(config: dict[str, Any]) -> dict[str, Any]:
    """A recorded config (results.json, a checkpoint's meta.json) in today's keys and defaults, as `to_dict` gives."""
    return make_config(upgrade_recorded(config)).to_dict()


def differences(recorded: dict[str, Any], wanted: Config) -> dict[str, Any]:
    """The keys whose recorded value differs from the wanted config's, {key: recorded value}: the one comparison of
    what ran against what is asked (a wanted precision `auto` matches what it chose)."""
    ran, want = recorded_config(recorded), wanted.to_dict()
    return {k: ran.get(k) for k in want if ran.get(k) != want[k] and not (k == "precision" and want[k] == "auto")}

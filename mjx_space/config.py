"""Experiment configuration: a frozen pydantic model, loaded from YAML (and `--set KEY=VALUE`) and validated.

This module imports neither JAX nor the rest of the package: it is the root of the layout, and the
other modules take their choices (modes, looks, ...) from it.
"""

from __future__ import annotations

import typing
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError, ValidationInfo, field_validator

MODES = ("nominal", "static", "dynamic")
ACTIVATIONS = ("selu", "relu")
PRECISIONS = ("float32", "bfloat16")
PRECISION_CHOICES = ("auto", *PRECISIONS)  # auto: the faster of the two on this machine (devices.precision_for)
INITS = ("torch", "lecun")
MOTOR_INPUTS = ("reference", "paper", "unwrapped", "cos_sin")
STATIC_BASES = ("room", "origin")
LOOKS = ("reference", "plain", "checker")
SHADINGS = ("reference", "phong")
OBJECTS = ("balanced", "replacement")
CAMERA_YAWS = ("fixed", "motor")
WORLDS = ("room", "ether")

MAX_GRID = 50_000  # evaluation grid states: the metric's pairs grow as the square

PACKAGE_FILE = Path(str(resources.files("mjx_space") / "experiments.yaml"))


def default_file() -> Path:
    """The experiments file used without --config: ./experiments.yaml if there is one, else the package's."""
    local = Path("experiments.yaml")
    return local if local.is_file() else PACKAGE_FILE


class ConfigError(ValueError):
    """A configuration that cannot be run; the message names the key and what it accepts."""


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


class Config(BaseModel):
    """One experiment. Defaults are the experiment the paper ran (docs/reference.md), with products in the precision that
    is faster on the machine (docs/precision.md)."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)

    n_runs: int = _int(1, "an integer >= 1 (independent runs)", 30)
    n_rooms: int = _int(1, "an integer >= 1 (rooms per run)", 10)
    n_transitions: int = _int(1, "an integer >= 1 (transitions per room)", 10_000)
    n_epochs: int = _int(1, "an integer >= 1", 50)
    batch_size: int = _int(1, "an integer >= 1, at most n_rooms * n_transitions", 128)
    lr: Number = Field(3e-3, gt=0, description="a number > 0 (Adam's initial learning rate)")
    lr_final_ratio: Number = Field(1e-2, gt=0, le=1, description="a number in (0, 1] (the rate after n_epochs, relative to lr)")
    dim_h: int = _int(1, "an integer >= 1 (dimension of the motor representation h)", 3)
    activation: Literal[ACTIVATIONS] = Field("selu", description="one of selu, relu")
    precision: Literal[PRECISION_CHOICES] = Field(
        "auto", description="one of auto, float32, bfloat16 (auto: bfloat16 on CPUs with AMX and on GPUs, float32 on other CPUs)")
    init: Literal[INITS] = Field(
        "torch", description="one of torch, lecun (torch: uniform weights and biases as PyTorch's nn.Linear; lecun: Flax's default)")
    motor_input: Literal[MOTOR_INPUTS] = Field(
        "reference", description="one of reference, paper, unwrapped, cos_sin "
                                 "(reference: the 5-D vector with the wrist's reading; paper: m, 4-D)")
    static_base: Literal[STATIC_BASES] = Field(
        "origin", description="one of origin, room (static mode's base: the origin for every room, or one hop per room)")
    look: Literal[LOOKS] = Field(
        "reference", description="one of reference, plain, checker (floor and walls: colours drawn per room over the "
                                 "reference's brightness ranges; the earlier pale floor and dark walls; jittered checkers)")
    texture_detail: Number = Field(
        1.0, ge=0, le=4, description="a number in [0, 4] (world-fixed fine detail on floor and walls, relative to the reference's; 0: none)")
    shading: Literal[SHADINGS] = Field(
        "reference", description="one of reference, phong (reference: direct light x 0.8 in shadow, view-independent specular; "
                                 "phong: only ambient in shadow, Blinn-Phong specular)")
    objects: Literal[OBJECTS] = Field(
        "balanced", description="one of balanced, replacement (the 16 objects' shapes: three or four of each kind, "
                                "or each drawn uniformly with replacement as the reference does)")
    n_joints: int = _int(1, "an integer in 1..8 (arm segments, each 1.5 m / n_joints)", 3, high=8)
    n_distractors: int = _int(0, "an integer in 0..8 (motor components that change nothing)", 1, high=8)
    camera_yaw: Literal[CAMERA_YAWS] = Field(
        "fixed", description="one of fixed, motor (fixed: a wrist compensates the arm's turn; motor: one more motor turns the camera)")
    turn_base: bool = Field(True, description="true or false (with camera_yaw motor: whether a hop also turns the base)")
    world: Literal[WORLDS] = Field(
        "room", description="one of room, ether (room: rendered rooms; ether: a smooth random sensory field per room, no pictures)")
    modes: Annotated[tuple[Literal[MODES], ...], BeforeValidator(_tuple)] = Field(
        MODES, min_length=1, description=f"a non-empty list of distinct modes from {list(MODES)}")
    resolution: int = _int(1, "an integer in 1..64 (image side in pixels)", 16, high=64)
    grid_n: int = Field(7, ge=2, validate_default=True, description=f"an integer >= 2 with grid_n ** n_motors <= {MAX_GRID:,} "
                        "(values per motor component on the evaluation grid; n_motors = n_joints + n_distractors, +1 for camera_yaw motor)")
    n_alphas: int = _int(2, "an integer >= 2 (points of the D(alpha) profile over [0, 10])", 21)
    noise_motor: Number = Field(0.0, ge=0, description="a number >= 0 (std of Gaussian noise on the motor states the network is given)")
    noise_sensor: Number = Field(0.0, ge=0, description="a number >= 0 (std of Gaussian noise on the scaled sensations the network is given)")
    chunk_epochs: int = _int(1, "an integer >= 1 (epochs between progress updates and checkpoints)", 5)
    runs_per_step: int = _int(0, "an integer >= 0 (runs trained together, a multiple of the device count; 0: one per device)", 0)

    @field_validator("modes")
    @classmethod
    def _distinct(cls, modes: tuple[str, ...]) -> tuple[str, ...]:
        if len(set(modes)) != len(modes):
            raise ValueError("modes repeat")
        return modes

    @field_validator("grid_n")
    @classmethod
    def _grid_fits(cls, grid_n: int, info: ValidationInfo) -> int:
        d = info.data
        n_motors = d.get("n_joints", 3) + (d.get("camera_yaw") == "motor") + d.get("n_distractors", 1)
        if grid_n**n_motors > MAX_GRID:
            raise ValueError(f"{grid_n}^{n_motors} grid states")
        return grid_n

    @field_validator("batch_size")
    @classmethod
    def _fits(cls, batch_size: int, info: ValidationInfo) -> int:
        n = info.data.get("n_rooms", 1) * info.data.get("n_transitions", 1)
        if batch_size > n:
            raise ValueError("batch larger than the data")
        return batch_size

    @property
    def mode_indices(self) -> tuple[int, ...]:
        """The modes as indices into MODES."""
        return tuple(MODES.index(m) for m in self.modes)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for results.json)."""
        d = self.model_dump()
        d["modes"] = list(self.modes)
        return d

    def replace(self, **changes: Any) -> Config:
        """A validated copy with some keys changed."""
        return make_config({**self.to_dict(), **changes})


CHOICES = {name: typing.get_args(f.annotation) for name, f in Config.model_fields.items()
           if typing.get_origin(f.annotation) is Literal}


def make_config(overrides: dict[str, Any], where: str = "config", set_keys: frozenset[str] = frozenset()) -> Config:
    """A validated Config from a mapping of overrides; ConfigError names the offending key.

    Keys in set_keys came from the command line and are reported as `--set` instead of `where`.
    """
    if not isinstance(overrides, dict):
        raise ConfigError(f"{where}: expected a mapping of keys to values, got {type(overrides).__name__}")
    try:
        return Config(**overrides)
    except ValidationError as e:
        err = e.errors()[0]
        key = str(err["loc"][0]) if err["loc"] else "?"
        at = "--set" if key in set_keys else where
        if err["type"] == "extra_forbidden":
            raise ConfigError(f"{at}: unknown key '{key}' (accepted: {', '.join(sorted(Config.model_fields))})") from None
        help_ = Config.model_fields[key].description if key in Config.model_fields else err["msg"]
        got = overrides.get(key, Config.model_fields[key].default if key in Config.model_fields else None)
        raise ConfigError(f"{at}: key '{key}' must be {help_}, got {got!r}") from None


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


def parse_set(items: list[str]) -> dict[str, Any]:
    """`KEY=VALUE` strings from the command line -> {key: value}, each value read as YAML (4, 3e-3, [nominal, static])."""
    out = {}
    for item in items:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set: expected KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = yaml.safe_load(text) if text.strip() else text
        except yaml.YAMLError:
            raise ConfigError(f"--set: cannot read the value of {key.strip()!r}: {text!r}") from None
    return out


def load_experiments(path: Path | str | None = None) -> dict[str, dict[str, Any]]:
    """The experiments of a YAML file: {name: overrides}, `defaults` merged into each."""
    path = Path(path) if path is not None else default_file()
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read it ({e.strerror})") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        at = f" at line {mark.line + 1}" if mark is not None else ""
        raise ConfigError(f"{path}: malformed YAML{at}: {getattr(e, 'problem', e)}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("experiments"), dict):
        raise ConfigError(f"{path}: expected a mapping with a key 'experiments' (name -> settings)")
    for key in doc:
        if key not in ("defaults", "experiments"):
            raise ConfigError(f"{path}: unknown top-level key '{key}' (accepted: defaults, experiments)")
    defaults = doc.get("defaults") or {}
    if not isinstance(defaults, dict):
        raise ConfigError(f"{path}: key 'defaults' must be a mapping of settings")
    out = {}
    for name, settings in doc["experiments"].items():
        if settings is not None and not isinstance(settings, dict):
            raise ConfigError(f"{path}: experiment '{name}' must be a mapping of settings")
        out[str(name)] = {**defaults, **(settings or {})}
    return out


def load_config(name: str, path: Path | str | None = None, overrides: dict[str, Any] | None = None) -> Config:
    """The validated Config of experiment `name` in the YAML file at path (default: `default_file()`), with overrides."""
    path = Path(path) if path is not None else default_file()
    experiments = load_experiments(path)
    if name not in experiments:
        raise ConfigError(f"{path}: no experiment '{name}' (available: {', '.join(experiments)})")
    overrides = overrides or {}
    return make_config({**experiments[name], **overrides}, where=f"{path}: experiment '{name}'",
                       set_keys=frozenset(overrides))

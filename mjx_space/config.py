"""Experiment configuration: a frozen dataclass, loaded from YAML and validated key by key."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from mjx_space.explore import MODES

DEFAULT_FILE = Path(__file__).resolve().parent.parent / "experiments.yaml"


class ConfigError(ValueError):
    """A configuration that cannot be run; the message names the key and what it accepts."""


@dataclass(frozen=True)
class Config:
    """One experiment. Defaults are the experiment the paper ran (docs/reference.md), with bfloat16 products (docs/precision.md)."""

    n_runs: int = 30
    n_rooms: int = 10
    n_transitions: int = 10_000
    n_epochs: int = 50
    batch_size: int = 128
    lr: float = 3e-3
    lr_final_ratio: float = 1e-2
    dim_h: int = 3
    activation: str = "selu"
    precision: str = "bfloat16"
    init: str = "torch"
    motor_input: str = "reference"
    static_base: str = "room"
    textures: str = "reference"
    modes: tuple[str, ...] = MODES
    resolution: int = 16
    grid_n: int = 7
    n_alphas: int = 21
    chunk_epochs: int = 5
    runs_per_step: int = 0

    @property
    def mode_indices(self) -> tuple[int, ...]:
        """The modes as indices into MODES."""
        return tuple(MODES.index(m) for m in self.modes)

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for results.json)."""
        d = dataclasses.asdict(self)
        d["modes"] = list(self.modes)
        return d


_HELP = {
    "n_runs": "an integer >= 1 (independent runs)",
    "n_rooms": "an integer >= 1 (rooms per run)",
    "n_transitions": "an integer >= 1 (transitions per room)",
    "n_epochs": "an integer >= 1",
    "batch_size": "an integer >= 1, at most n_rooms * n_transitions",
    "lr": "a number > 0 (Adam's initial learning rate)",
    "lr_final_ratio": "a number in (0, 1] (the rate after n_epochs, relative to lr)",
    "dim_h": "an integer >= 1 (dimension of the motor representation h)",
    "activation": "one of selu, relu",
    "precision": "one of float32, bfloat16",
    "init": "one of torch, lecun (torch: uniform weights and biases as PyTorch's nn.Linear; lecun: Flax's default)",
    "motor_input": "one of reference, paper, unwrapped, cos_sin (reference: the 5-D vector with the wrist's reading; paper: m, 4-D)",
    "static_base": "one of room, origin (static mode's base: one hop per room, or the origin for every room)",
    "textures": "one of reference, checker (floor and walls: low-contrast as the reference's, or jittered checkers)",
    "modes": f"a non-empty list of distinct modes from {list(MODES)}",
    "resolution": "an integer in 1..64 (image side in pixels)",
    "grid_n": "an integer >= 2 (values per motor component on the evaluation grid)",
    "n_alphas": "an integer >= 2 (points of the D(alpha) profile over [0, 10])",
    "chunk_epochs": "an integer >= 1 (epochs between progress updates and checkpoints)",
    "runs_per_step": "an integer >= 0 (runs trained together; 0: one per device)",
}


CHOICES = {
    "activation": ("selu", "relu"),
    "precision": ("float32", "bfloat16"),
    "init": ("torch", "lecun"),
    "motor_input": ("reference", "paper", "unwrapped", "cos_sin"),
    "static_base": ("room", "origin"),
    "textures": ("reference", "checker"),
}


def _check(name: str, value: Any, where: str) -> Any:
    def fail() -> ConfigError:
        return ConfigError(f"{where}: key '{name}' must be {_HELP[name]}, got {value!r}")

    if name in CHOICES:
        if value not in CHOICES[name]:
            raise fail()
        return value
    if name == "modes":
        if not isinstance(value, (list, tuple)) or not value or len(set(value)) != len(value):
            raise fail()
        if any(not isinstance(m, str) or m not in MODES for m in value):
            raise fail()
        return tuple(value)
    if name in ("lr", "lr_final_ratio"):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise fail()
        if value <= 0 or (name == "lr_final_ratio" and value > 1):
            raise fail()
        return float(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise fail()
    low = {"runs_per_step": 0, "grid_n": 2, "n_alphas": 2}.get(name, 1)
    if value < low or (name == "resolution" and value > 64):
        raise fail()
    return value


def make_config(overrides: dict[str, Any], where: str = "config") -> Config:
    """A validated Config from a mapping of overrides; ConfigError names the offending key."""
    if not isinstance(overrides, dict):
        raise ConfigError(f"{where}: expected a mapping of keys to values, got {type(overrides).__name__}")
    known = {f.name for f in fields(Config)}
    for key in overrides:
        if key not in known:
            raise ConfigError(f"{where}: unknown key '{key}' (accepted: {', '.join(sorted(known))})")
    cfg = Config(**{k: _check(k, v, where) for k, v in overrides.items()})
    if cfg.batch_size > cfg.n_rooms * cfg.n_transitions:
        raise ConfigError(f"{where}: key 'batch_size' must be {_HELP['batch_size']}, got {cfg.batch_size}")
    return cfg


def load_experiments(path: Path | str = DEFAULT_FILE) -> dict[str, dict[str, Any]]:
    """The experiments of a YAML file: {name: overrides}, `defaults` merged into each."""
    path = Path(path)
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


def load_config(name: str, path: Path | str = DEFAULT_FILE) -> Config:
    """The validated Config of experiment `name` in the YAML file at path."""
    experiments = load_experiments(path)
    if name not in experiments:
        raise ConfigError(f"{path}: no experiment '{name}' (available: {', '.join(experiments)})")
    return make_config(experiments[name], where=f"{path}: experiment '{name}'")

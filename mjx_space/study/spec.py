"""A study as data: the `studies:` section of an experiments file, parsed and checked against its settings' configs.

    studies:
      wide_h:
        baseline: {experiment: quick, set: {precision: float32}}   # or just: baseline: quick
        runs: 10
        seed: 0
        settings:
          default: {}
          h4: {dim_h: 4}                       # overrides; `experiment:` picks another base, `seed:` another seed
        claims:                                # registered before the first run; one Holm family
          - {measure: D0, a: h4/nominal, b: default/nominal, direction: at_most, margin: 1.25, text: "..."}
          - {measure: D0, setting: [default, h4], a: nominal, b: static, direction: less}
        explore:                               # looked at to learn, reported apart, never "shown"
          - {measure: sv3_sv2, a: h4/nominal, b: default/nominal, direction: greater}

A side is `SETTING/MODE`, or a mode alone with the claim's `setting:` (one setting, a list, or `all`, which makes one
claim per setting). A measure is any number a run records (D0, D10, final_loss, the dimension estimates, a plugin
measure's), one of DERIVED, `dim_h_count@T` (h's count of singular values over T x the first), or one of the shape
measures computed from each run's embedding (`mjx_space.shape.MEASURES`).
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import jax
import jax.numpy as jnp

from mjx_space.config import Config, ConfigError, motor_count
from mjx_space.experiments import default_file, load_config, load_experiments, read_yaml
from mjx_space.inference import DIRECTIONS, TRENDS
from mjx_space.lifetime import MEASURES as SWITCH_MEASURES
from mjx_space.measures import measure
from mjx_space.results import DIMS, HELDOUT, METRICS, POSE_METRICS, SHARES
from mjx_space.shape import MEASURES
from mjx_space.train import SENSED, reads_sensations
from mjx_space.warp import MEASURES as WARP_MEASURES

RECORDED = METRICS + DIMS + ("final_loss",)
DERIVED = {
    "sv3_sv2": "h's third centred singular value over its second (0 for h of 2 dimensions)",
    "sv3_sv2_p": "p's third centred singular value over its second",
}
COUNT_AT = re.compile(r"^dim_(h|p)_count@(0?\.\d+)$")
PAIR = re.compile(r"^(hdist_D0|hdist_D10|procrustes)@(.+)$")  # this run's h against the same run's h in setting \2
STUDY_KEYS = ("baseline", "runs", "seed", "settings", "grid", "claims", "explore", "description", "tables", "figure")
TABLES = {
    "changes": "each setting's median paired change of D0 and D10 against the first setting",
    "directions": "what h's principal directions past the second hold (space, a bend, neither)",
    "split": "h's dimensions split into its part affine in p and the rest",
    "wrap": "the first motor's circle: h's gap between its ends, D away from them",
    "height": "how the median run's h holds the sensor's height (a 3-D p)",
}
FIGURE = ("D0", "D10")  # runs.png's measures unless a study's figure: names others
CLAIM_KEYS = ("measure", "measure_b", "a", "b", "direction", "margin", "bounds", "why", "setting", "text", "trend")


@dataclass(frozen=True)
class Claim:
    """One paired comparison: measure on side a against side b (each (setting, mode)), in a direction."""

    measure: str
    a: tuple[str, str]
    b: tuple[str, str]
    direction: str
    margin: float | None = None
    text: str = ""
    bounds: tuple[float, float] | None = None  # direction equivalent: a / b inside (low, high)
    why: str = field(default="", compare=False)  # why the margin or bounds are that size: outside the hash
    measure_b: str | None = None  # side b's measure, where it is another than side a's (the same runs, two measures)
    series: tuple[tuple[str, str], ...] = ()  # a trend's sides, in its axis's order (b the first, a the last)
    trend: str | None = None  # the grid's axis a trend runs along

    @property
    def trend_keys(self) -> set[str]:
        """The keys that change along a trend's series (its axis and the keys zipped with it)."""
        cells = [dict(kv.split("=", 1) for kv in label.split(",")) for label, _ in self.series]
        return {k for k in cells[0] if len({c.get(k) for c in cells}) > 1} if cells else set()

    @property
    def measure_of_b(self) -> str:
        """The measure read on side b."""
        return self.measure_b or self.measure

    @property
    def label(self) -> str:
        """'D0 h4/nominal <= 1.25 x default/nominal', 'D0 new/nominal within [0.8, 1.25] x ref/nominal'."""
        if self.trend is not None:
            fixed = ",".join(kv for kv in self.a[0].split(",") if kv.split("=")[0] not in self.trend_keys)
            return f"{self.measure} {self.a[1]} {self.direction} along {self.trend}" + (f" at {fixed}" if fixed else "")
        if self.direction == "equivalent":
            rel = f"within [{self.bounds[0]:g}, {self.bounds[1]:g}] x"
        elif self.direction == "at_most":
            rel = f"<= {self.margin:g} x"
        else:
            rel = {"less": "<", "greater": ">", "differs": "vs"}[self.direction]
        b = f"{self.measure_b} {'/'.join(self.b)}" if self.measure_b else "/".join(self.b)
        return f"{self.measure} {'/'.join(self.a)} {rel} {b}"

    def as_dict(self) -> dict:
        """Plain data, the hash's input."""
        return (
            {
                "measure": self.measure,
                "a": "/".join(self.a),
                "b": "/".join(self.b),
                "direction": self.direction,
                "margin": self.margin,
                "text": self.text,
            }
            | ({"bounds": list(self.bounds)} if self.bounds is not None else {})
            | ({"measure_b": self.measure_b} if self.measure_b else {})
            | ({"trend": self.trend, "series": ["/".join(s) for s in self.series]} if self.trend else {})
        )

    @property
    def sha256(self) -> str:
        """The hash of what the claim says (any change to it is a new claim)."""
        return hashlib.sha256(json.dumps(self.as_dict(), sort_keys=True).encode()).hexdigest()


@dataclass(frozen=True)
class Setting:
    """One sweep of a study: an experiment of the file with overrides, its run count and seed."""

    label: str
    experiment: str
    overrides: dict[str, Any]
    runs: int
    seed: int
    lines: dict[str, str] = field(default_factory=dict, compare=False)  # each override's 'FILE:LINE'


@dataclass(frozen=True)
class Study:
    """A study: its settings, its registered claims (one family) and its exploratory comparisons."""

    name: str
    file: Path
    settings: dict[str, Setting]
    claims: tuple[Claim, ...]
    explore: tuple[Claim, ...]
    description: str = ""
    tables: tuple[str, ...] = ()
    figure: tuple[str, ...] = FIGURE
    configs: dict[str, Config] = field(default_factory=dict, compare=False, repr=False)

    def config(self, label: str) -> Config:
        """The validated Config of one setting."""
        if label not in self.configs:
            s = self.settings[label]
            self.configs[label] = load_config(s.experiment, self.file, {**s.overrides, "n_runs": s.runs}, s.lines)
        return self.configs[label]


def _doc(path: Path) -> dict:
    load_experiments(path)  # the file's own errors, in one line
    return read_yaml(Path(path).read_text()) or {}


def load_studies(path: Path | str | None = None) -> dict[str, dict]:
    """The raw `studies:` section of an experiments file ({} when it has none)."""
    path = Path(path) if path is not None else default_file()
    studies = _doc(path).get("studies") or {}
    if not isinstance(studies, dict):
        raise ConfigError(f"{path}: key 'studies' must be a mapping of study names to studies")
    return studies


def _side(text: Any, setting: str | None, where: str) -> tuple[str, str]:
    if not isinstance(text, str) or not text:
        raise ConfigError(f"{where}: a side must be 'SETTING/MODE' or a mode with the claim's setting:, got {text!r}")
    if "/" in text:
        label, _, mode = text.rpartition("/")
        return label, mode
    if setting is None:
        raise ConfigError(
            f"{where}: side {text!r} names no setting: write 'SETTING/{text}' or give the claim a setting:"
        )
    return setting, text


def _trend_claims(c: dict, at: str, grid: dict[str, dict[str, Any]], text: str) -> list[Claim]:
    """A trend claim's expansion: one per combination of the grid's other keys, its series the cells along the axis
    in the order written (the keys zipped with the axis change with it)."""
    axis, mode, direction = str(c["trend"]), c["a"], c["direction"]
    if direction not in TRENDS:
        raise ConfigError(f"{at}: a trend's direction must be one of {', '.join(TRENDS)}, got {direction!r}")
    if not isinstance(mode, str) or "/" in mode or "b" in c or "setting" in c:
        raise ConfigError(f"{at}: a trend names its mode as a: MODE, with neither b: nor setting:")
    if not grid or not all(axis in v for v in grid.values()):
        raise ConfigError(f"{at}: trend: '{axis}' is not an axis of the study's grid ({', '.join(_axes(grid))})")
    order = list(dict.fromkeys(str(v[axis]) for v in grid.values()))
    if len(order) < 3:
        raise ConfigError(f"{at}: trend: '{axis}' has {len(order)} values; a trend needs at least 3")
    moving = {k for k in _axes(grid) if k == axis or _zipped_with(grid, axis, k)}
    groups: dict[tuple, list[str]] = {}
    for label, values in grid.items():
        groups.setdefault(tuple((k, str(v)) for k, v in values.items() if k not in moving), []).append(label)
    out = []
    for labels in groups.values():
        labels = sorted(labels, key=lambda lb: order.index(str(grid[lb][axis])))
        series = tuple((lb, mode) for lb in labels)
        out.append(Claim(str(c["measure"]), series[-1], series[0], direction, None, text, series=series, trend=axis))
    return out


def _axes(grid: dict[str, dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(k for v in grid.values() for k in v))


def _zipped_with(grid: dict[str, dict[str, Any]], axis: str, key: str) -> bool:
    """Whether key changes together with axis in every cell (a zipped partner): each axis value has one key value."""
    pairs = {(str(v[axis]), str(v[key])) for v in grid.values()}
    return len(pairs) == len({a for a, _ in pairs}) == len({b for _, b in pairs})


def _claims(
    raw: Any, settings: dict[str, Setting], where: str, explore: bool = False, grid: dict | None = None
) -> list[Claim]:
    if raw is None:
        return []
    if not isinstance(raw, list):
        raise ConfigError(f"{where}: expected a list of claims")
    out = []
    for i, c in enumerate(raw):
        at = f"{where}[{i}]"
        if not isinstance(c, dict):
            raise ConfigError(f"{at}: expected a mapping (measure, a, b, direction, ...)")
        if unknown := [k for k in c if k not in CLAIM_KEYS]:
            raise ConfigError(f"{at}: unknown key '{unknown[0]}' (accepted: {', '.join(CLAIM_KEYS)})")
        if "trend" in c:
            if "measure" not in c or "a" not in c or "direction" not in c:
                raise ConfigError(f"{at}: a trend needs measure:, a: MODE and direction: (increasing or decreasing)")
            out += _trend_claims(c, at, grid or {}, str(c.get("text", "")))
            continue
        for key in ("measure", "a", "b", "direction"):
            if key not in c:
                raise ConfigError(f"{at}: missing key '{key}'")
        direction = c["direction"]
        if direction not in DIRECTIONS:
            raise ConfigError(f"{at}: direction must be one of {', '.join(DIRECTIONS)}, got {direction!r}")
        if direction == "differs" and not explore:
            raise ConfigError(
                f"{at}: direction differs (two-sided) is for explore: entries; a claim says which way, "
                "or at_most with a margin for 'no worse'"
            )
        margin = c.get("margin")
        if direction == "at_most" and (not isinstance(margin, (int, float)) or isinstance(margin, bool) or margin <= 0):
            raise ConfigError(f"{at}: direction at_most needs margin: a ratio > 0 (e.g. 1.25), got {margin!r}")
        if direction != "at_most" and margin is not None:
            raise ConfigError(f"{at}: margin is for direction at_most only")
        bounds, why = c.get("bounds"), c.get("why", "")
        if direction == "equivalent":
            if not (
                isinstance(bounds, list)
                and len(bounds) == 2
                and all(isinstance(x, int | float) and not isinstance(x, bool) for x in bounds)
                and 0 < bounds[0] < 1 < bounds[1]
            ):
                raise ConfigError(
                    f"{at}: direction equivalent needs bounds: [LOW, HIGH], ratios with 0 < LOW < 1 < HIGH "
                    f"(e.g. [0.8, 1.25]), got {bounds!r}"
                )
            if not isinstance(why, str) or not why.strip():
                raise ConfigError(
                    f"{at}: equivalence bounds need why: where their size comes from (data before the study)"
                )
        elif bounds is not None:
            raise ConfigError(f"{at}: bounds are for direction equivalent only")
        if not isinstance(why, str):
            raise ConfigError(f"{at}: why must be text, got {why!r}")
        chosen = c.get("setting")
        labels = list(settings) if chosen == "all" else chosen if isinstance(chosen, list) else [chosen]
        for label in labels:
            a, b = _side(c["a"], label, at), _side(c["b"], label, at)
            out.append(
                Claim(
                    str(c["measure"]),
                    a,
                    b,
                    direction,
                    None if margin is None else float(margin),
                    str(c.get("text", "")),
                    None if bounds is None else (float(bounds[0]), float(bounds[1])),
                    why.strip(),
                    None if c.get("measure_b") is None else str(c["measure_b"]),
                )
            )
    return out


def cell_label(values: dict[str, Any]) -> str:
    """A grid cell's setting label from its values: 'n_rooms=3,n_transitions=1000'; a list's items joined by 'x'
    ('encoder_hidden=15x10x5'), so that a label's commas separate its keys alone."""
    show = lambda v: "x".join(str(x) for x in v) if isinstance(v, (list, tuple)) else str(v)  # noqa: E731
    return ",".join(f"{k}={show(v)}" for k, v in values.items())


def grid_cells(raw: Any, where: str) -> dict[str, dict[str, Any]]:
    """A `grid:` entry's cells, {label: overrides}: every combination of the `cross:` axes' values, each with every
    row of the `zip:` axes (keys that change together, one value of each per row), in the order written."""
    if not isinstance(raw, dict) or not raw or set(raw) - {"cross", "zip"}:
        raise ConfigError(f"{where}: grid must be a mapping with cross: and/or zip: (each {{KEY: [VALUES]}})")
    axes = {}
    for part in ("cross", "zip"):
        given = raw.get(part) or {}
        if not isinstance(given, dict) or not all(isinstance(v, list) and v for v in given.values()):
            raise ConfigError(f"{where}: grid {part}: expected {{KEY: [VALUE, ...]}} with non-empty lists")
        if part == "zip" and len({len(v) for v in given.values()}) > 1:
            sizes = ", ".join(f"{k}: {len(v)}" for k, v in given.items())
            raise ConfigError(f"{where}: grid zip: its lists must be as long as each other ({sizes})")
        if twice := set(given) & set(axes.get("cross", {})):
            raise ConfigError(f"{where}: grid: key '{sorted(twice)[0]}' is both crossed and zipped")
        axes[part] = {str(k): v for k, v in given.items()}
    zipped = [dict(zip(axes["zip"], row, strict=True)) for row in zip(*axes["zip"].values(), strict=True)] or [{}]
    cells: list[dict[str, Any]] = [{}]
    for key, values in axes["cross"].items():
        cells = [c | {key: v} for c in cells for v in values]
    out = {}
    for c in cells:
        for z in zipped:
            values = c | z
            if (label := cell_label(values)) in out:
                raise ConfigError(f"{where}: grid: the cell {label} appears twice")
            out[label] = values
    return out


def parse_study(name: str, raw: Any, path: Path) -> Study:
    """A validated Study, or ConfigError in one line naming what is wrong."""
    where = f"{path}: study '{name}'"
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a mapping ({', '.join(STUDY_KEYS)})")
    if unknown := [k for k in raw if k not in STUDY_KEYS]:
        raise ConfigError(f"{where}: unknown key '{unknown[0]}' (accepted: {', '.join(STUDY_KEYS)})")
    base = raw.get("baseline")
    if isinstance(base, str):
        base = {"experiment": base}
    if not isinstance(base, dict) or "experiment" not in base or set(base) - {"experiment", "set"}:
        raise ConfigError(
            f"{where}: baseline must be an experiment's name or {{experiment: NAME, set: {{KEY: VALUE}}}}"
        )
    experiments = load_experiments(path)
    runs, seed = raw.get("runs"), raw.get("seed", 0)
    for key, value, low in (("runs", runs, 1), ("seed", seed, 0)):
        if not isinstance(value, int) or isinstance(value, bool) or value < low:
            raise ConfigError(f"{where}: {key} must be an integer >= {low}, got {value!r}")
    raw_settings, grid_lines, grid = raw.get("settings") or {}, {}, {}
    if raw.get("grid") is not None:
        if isinstance(raw["grid"], dict):
            grid_lines = {
                k: f"{path}:{n}" for part in raw["grid"].values() for k, n in getattr(part, "lines", {}).items()
            }
        cells = grid = grid_cells(raw["grid"], where)
        if clash := set(cells) & set(raw_settings):
            raise ConfigError(f"{where}: setting '{sorted(clash)[0]}' is also a cell of the grid")
        raw_settings = {**raw_settings, **cells}
    if not isinstance(raw_settings, dict) or not raw_settings:
        raise ConfigError(
            f"{where}: settings must be a mapping of labels to overrides ({{}} for the baseline itself), or a grid"
        )
    settings = {}
    base_lines = {k: f"{path}:{n}" for k, n in getattr(base.get("set"), "lines", {}).items()}
    for label, over in raw_settings.items():
        over_lines = {k: f"{path}:{n}" for k, n in getattr(over, "lines", {}).items()} or grid_lines
        label, over = str(label), dict(over or {})
        if "/" in label:
            raise ConfigError(f"{where}: setting label {label!r} may not contain '/'")
        experiment = over.pop("experiment", base["experiment"])
        if experiment not in experiments:
            raise ConfigError(
                f"{where}: setting '{label}': no experiment '{experiment}' (available: {', '.join(experiments)})"
            )
        s_seed, s_runs = over.pop("seed", seed), over.pop("n_runs", runs)
        overrides = {**(base.get("set") or {}), **over}
        lines = {k: v for k, v in (base_lines | over_lines).items() if k in overrides}
        settings[label] = Setting(label, experiment, overrides, s_runs, s_seed, lines)
    claims = _claims(raw.get("claims"), settings, f"{where}: claims", grid=grid)
    explore = _claims(raw.get("explore"), settings, f"{where}: explore", explore=True, grid=grid)
    if not claims and not explore:
        raise ConfigError(f"{where}: no claims and nothing to explore")
    tables, figure = raw.get("tables") or [], raw.get("figure") or list(FIGURE)
    if not isinstance(tables, list) or (bad := [t for t in tables if t not in TABLES]):
        raise ConfigError(
            f"{where}: tables must be a list of {', '.join(TABLES)}, got"
            f" {bad[0] if isinstance(tables, list) else tables!r}"
        )
    if not isinstance(figure, list) or not all(isinstance(f, str) for f in figure):
        raise ConfigError(f"{where}: figure must be a list of measures, got {figure!r}")
    study = Study(
        name,
        Path(path),
        settings,
        tuple(claims),
        tuple(explore),
        str(raw.get("description", "")),
        tuple(tables),
        tuple(figure),
    )
    for label in settings:
        try:
            study.config(label)
        except ConfigError as e:
            raise ConfigError(f"{where}: setting '{label}': {e}") from None
    _check_claims(study, where)
    for f in study.figure:
        pair = PAIR.match(f)
        known = (
            (pair[2] in settings)
            if pair
            else any(f in measures_of(study.config(label)) or COUNT_AT.match(f) for label in settings)
        )
        if not known:
            raise ConfigError(f"{where}: figure: unknown measure '{f}' (a per-run measure, as a claim's)")
    return study


def _check_claims(study: Study, where: str) -> None:
    labels = {c.label for c in study.claims}
    if len(labels) != len(study.claims):
        raise ConfigError(f"{where}: a claim is listed twice")
    for c in study.claims + study.explore:
        for (label, mode), name in ((c.a, c.measure), (c.b, c.measure_of_b)):
            if label not in study.settings:
                raise ConfigError(
                    f"{where}: claim '{c.label}': no setting '{label}' (settings: {', '.join(study.settings)})"
                )
            modes = study.config(label).modes
            if mode not in modes:
                raise ConfigError(
                    f"{where}: claim '{c.label}': setting '{label}' has no mode '{mode}' (modes: {', '.join(modes)})"
                )
            known = measures_of(study.config(label))
            if pair := PAIR.match(name):
                if pair[2] not in study.settings:
                    raise ConfigError(
                        f"{where}: claim '{c.label}': measure '{name}' names no setting '{pair[2]}' "
                        f"(settings: {', '.join(study.settings)})"
                    )
                if mode not in study.config(pair[2]).modes:
                    raise ConfigError(
                        f"{where}: claim '{c.label}': setting '{pair[2]}' has no mode '{mode}' to compare with"
                    )
            elif name not in known and not COUNT_AT.match(name):
                raise ConfigError(
                    f"{where}: claim '{c.label}': unknown measure '{name}' (known: {', '.join(sorted(known))}, "
                    "dim_h_count@T, hdist_D0@SETTING, hdist_D10@SETTING, procrustes@SETTING)"
                )
        sa, sb = study.settings[c.a[0]], study.settings[c.b[0]]
        if (sa.seed, sa.runs) != (sb.seed, sb.runs):
            raise ConfigError(
                f"{where}: claim '{c.label}': settings '{sa.label}' and '{sb.label}' cannot pair: "
                f"seed {sa.seed} with {sa.runs} runs against seed {sb.seed} with {sb.runs}"
            )
        if c.a == c.b and c.measure_of_b == c.measure:
            raise ConfigError(f"{where}: claim '{c.label}' compares a side with itself")


def measures_of(cfg: Config) -> set[str]:
    """The per-run measures a setting's runs will have: recorded, derived, shape and its plugin measures' names."""
    known = set(RECORDED) | set(DERIVED) | set(MEASURES)
    if cfg.camera_yaw == "motor":
        known |= set(POSE_METRICS + SHARES)
    if cfg.schedule:
        known |= set(SWITCH_MEASURES)
    if cfg.warp > 0:
        known |= set(WARP_MEASURES)
    if cfg.n_heldout > 0:
        known.add(HELDOUT)
    if reads_sensations(cfg):
        known |= set(SENSED)
    if cfg.measures:
        known |= plugin_measure_names(cfg)
    return known


def plugin_measure_names(cfg: Config) -> set[str]:
    """The names a config's plugin measures return, from their shapes alone (jax.eval_shape, nothing computed)."""
    n_motors = motor_count(cfg.to_dict())
    dim_p = 2 if cfg.arm == "planar" and cfg.lift == 0 and cfg.body is None else 3
    names = set()
    for name in cfg.measures:
        shapes = jax.eval_shape(
            measure(name),
            jax.ShapeDtypeStruct((64, cfg.dim_h), jnp.float32),
            jax.ShapeDtypeStruct((64, dim_p), jnp.float32),
            jax.ShapeDtypeStruct((64, n_motors), jnp.float32),
        )
        names |= set(shapes)
    return names


def get_study(name: str, path: Path | str | None = None) -> Study:
    """The named study of an experiments file, validated."""
    path = Path(path) if path is not None else default_file()
    studies = load_studies(path)
    if name not in studies:
        raise ConfigError(f"{path}: no study '{name}' (available: {', '.join(studies) or 'none'})")
    return parse_study(name, studies[name], path)

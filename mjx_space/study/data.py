"""A study folder's files, read once: each setting's run records (finished or not), its shape measures, and any
measure's value per run, recorded, derived or computed from the embeddings."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from mjx_space import shape
from mjx_space.ledger import finished_runs
from mjx_space.results import dimension_count
from mjx_space.study.spec import COUNT_AT, PAIR, Study

UNFINISHED = "unfinished_runs.json"


@dataclass
class SettingData:
    """One setting's files, read: its run records, whether it finished, its shape measures and its pairs' (kept)."""

    runs: list[dict]
    finished: bool
    modes: tuple[str, ...]
    shapes: dict | None = None
    pairs: dict[str, dict] = field(default_factory=dict)

    @property
    def n_runs(self) -> int:
        """The runs it has records of."""
        return len({r["run"] for r in self.runs})


@dataclass
class StudyData:
    """Every setting's files in a study's folder, read once (`load_data`)."""

    folder: Path
    settings: dict[str, SettingData]

    def __getitem__(self, label: str) -> SettingData:
        return self.settings[label]


def setting_runs(folder: Path) -> tuple[list[dict], bool]:
    """A setting's run records and whether it is finished (results.json), from its checkpoints or as published
    otherwise."""
    if (folder / "results.json").exists():
        return json.loads((folder / "results.json").read_text())["runs"], True
    if (folder / "checkpoints").is_dir() and (runs := finished_runs(folder / "checkpoints")):
        return runs, False
    if (folder / UNFINISHED).exists():
        return json.loads((folder / UNFINISHED).read_text()), False
    return [], False


def value(rec: dict, measure: str, shapes: dict | None) -> float:
    """One run and mode's value of a measure: recorded, derived, a count at a threshold or a shape measure (NaN if
    absent)."""
    if measure in rec and isinstance(rec[measure], (int, float)):
        return float(rec[measure])
    if measure in ("sv3_sv2", "sv3_sv2_p"):
        sv = rec["sv_p" if measure.endswith("_p") else "sv_h"]
        return sv[2] / sv[1] if len(sv) > 2 else 0.0
    if m := COUNT_AT.match(measure):
        return float(dimension_count(rec[f"sv_{m[1]}"], float(m[2])))
    if measure in shape.MEASURES and shapes is not None:
        got = shapes.get(str(rec["run"]), {}).get(rec["mode"], {})
        return float(got[measure]) if measure in got else float("nan")
    return float("nan")


def side_values(data: StudyData, side: tuple[str, str], measure: str) -> dict[int, float]:
    """{run: value} of one (setting, mode); for a pair measure (NAME@OTHER), each run's h against the same run's in
    OTHER."""
    label, mode = side
    s = data[label]
    runs, shapes = s.runs, s.shapes
    if pair := PAIR.match(measure):
        found = s.pairs.get(pair[2])
        if found is None:
            found = s.pairs[pair[2]] = shape.of_pair(data.folder, label, pair[2], s.modes) or {}
        return {int(run): v[mode][pair[1]] for run, v in found.items() if mode in v and pair[1] in v[mode]}
    return {r["run"]: value(r, measure, shapes) for r in runs if r["mode"] == mode}


def load_data(study: Study, folder: Path) -> StudyData:
    """Every setting's runs, whether it is finished, and its shape measures (from its files, computed once and kept)."""
    settings = {}
    for label in study.settings:
        runs, done = setting_runs(folder / label)
        modes = study.config(label).modes
        settings[label] = SettingData(runs, done, modes, shape.of_sweep(folder / label, modes) if runs else None)
    return StudyData(folder, settings)

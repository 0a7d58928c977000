"""A study's analysis from its files alone: every setting's runs, the registered claims tested as one Holm family,
the exploratory comparisons, and the tables (`study.tables`).

Each setting's runs come from its results.json (finished) or its checkpoints' runs.json (unfinished, said so); the shape
measures from its shape.json (or its embeddings). A claim not registered before its settings started, and every
`explore:` entry, is exploratory: its raw p is given, never a verdict.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mjx_space import inference
from mjx_space.config import differences
from mjx_space.results import dimension_count
from mjx_space.study import tables
from mjx_space.study.data import StudyData, load_data, side_values, value
from mjx_space.study.registration import read_registration, registered_claims, registration_status
from mjx_space.study.spec import PAIR, Claim, Study


@dataclass
class Analysis:
    """A study's analysis: report.json's content, each table's lines of report.md, and the data they came from."""

    report: dict
    lines: dict[str, list[str]]
    data: StudyData

    def per_run(self, label: str, mode: str, measure: str) -> dict[int, float]:
        """{run: value} of a measure in one setting and mode ({} for a pair measure against the setting itself)."""
        pair = PAIR.match(measure)
        return {} if pair and pair[2] == label else side_values(self.data, (label, mode), measure)


SIZES = ("n_runs", "n_rooms", "n_transitions", "n_epochs")  # a setting's sizes, beside the paper's (Config's defaults)
THRESHOLDS = (0.05, 0.1, 0.2)  # the count of h's singular values over each share of the first, side by side
ESTIMATES = (
    "dim_jac_count",
    "id_twonn_h",
    "id_mle_h",
    "id_lpca_h",
    "probe_r2",
    "id_twonn_p",
)  # beside the counts, where recorded
SCALES = tuple(
    f"id_twonn_{s}_{x}" for x in ("h", "p") for s in ("discard1", "discard25", "discard50", "every2", "every4")
)  # TwoNN over scales (exploratory), where recorded


def test_claim(data: StudyData, c: Claim) -> dict:
    """A claim's paired test over the runs both sides have (NaN values dropped), with its label and what it says."""
    out = {"label": c.label, **c.as_dict(), **({"why": c.why} if c.why else {})}
    if c.a[0] not in data.settings or c.b[0] not in data.settings:
        return out | {"runs": [], "pairs": 0, "n": 0, "p": None, "testable": False, "smallest_p": 1.0, "missing": True}
    missing = {"pairs": 0, "n": 0, "p": None, "testable": False, "smallest_p": 1.0, "missing": True}
    if c.series:
        if any(s[0] not in data.settings for s in c.series):
            return out | {"runs": []} | missing
        sides = [side_values(data, s, c.measure) for s in c.series]
        runs = sorted(r for r in set.intersection(*map(set, sides)) if all(np.isfinite(v[r]) for v in sides))
        out["runs"] = runs
        if len(runs) < 2:
            return out | missing
        return out | inference.trend_test(np.array([[v[r] for v in sides] for r in runs]), c.direction)
    a, b = side_values(data, c.a, c.measure), side_values(data, c.b, c.measure_of_b)
    runs = sorted(r for r in set(a) & set(b) if np.isfinite(a[r]) and np.isfinite(b[r]))
    out["runs"] = runs
    if len(runs) < 1:
        return out | {"pairs": 0, "n": 0, "p": None, "testable": False, "smallest_p": 1.0, "missing": True}
    return out | inference.paired_test(
        np.array([a[r] for r in runs]), np.array([b[r] for r in runs]), c.direction, c.margin, bounds=c.bounds
    )


def ran_as(study: Study, folder: Path, label: str) -> dict:
    """The keys whose recorded value (the setting's results.json in today's keys) differs from the entry's config."""
    path = folder / label / "results.json"
    return differences(json.loads(path.read_text())["config"], study.config(label)) if path.exists() else {}


def analyse(study: Study, folder: Path) -> Analysis:
    """report.json's content: per setting its state and counts, the family's tests and the exploratory ones."""
    folder = Path(folder)
    reg = read_registration(folder)
    if reg is not None and reg.get("study") != study.name:  # another study's folder: nothing here is registered
        reg = None
    data = load_data(study, folder)
    confirm, explore = [], []
    entry = {c.sha256 for c in study.claims}
    compares = {(c.measure, c.a, c.b) for c in study.claims}
    gone = [c for c in registered_claims(reg) if c.sha256 not in entry]  # the registered claims the entry lost
    for c in [*study.claims, *gone]:
        registered, status = registration_status(c, reg)
        if c.sha256 not in entry:
            edited = (c.measure, c.a, c.b) in compares
            why = "the study's entry now differs from it" if edited else "no longer in the study's entry"
            status += f" (warning: {why}; tested as registered)"
        t = test_claim(data, c) | {"registration": status}
        (confirm if registered else explore).append(t)
    explore += [test_claim(data, c) | {"registration": "exploratory: an explore: entry"} for c in study.explore]
    complete = [t for t in confirm if not t.get("missing")]
    corrected = inference.correct(complete)

    def absent(t: dict) -> str:
        sides = [side.split("/")[0] for side in (t["a"], t["b"])]
        if any(label not in data.settings for label in sides):
            return "its setting is no longer in the study's entry"
        ran = all(data[label].runs for label in sides)
        return "no value of this measure on both sides" if ran else "not run yet"

    confirm = corrected + [t | {"verdict": absent(t)} for t in confirm if t.get("missing")]
    for t in explore:
        t["verdict"] = "exploratory" if not t.get("missing") else absent(t)
        t["p_adjusted"] = None
        if t.get("testable") is False and not t.get("missing"):
            t["verdict"] = f"exploratory; cannot be shown at {t['n']} pairs"
    settings = {}
    for label in study.settings:
        d, s = data[label], study.settings[label]
        cfg = study.config(label)
        entry = {
            "experiment": s.experiment,
            "sizes": {k: getattr(cfg, k) for k in SIZES},
            "overrides": s.overrides,
            "seed": s.seed,
            "runs_planned": s.runs,
            "runs_done": d.n_runs,
            "finished": d.finished,
            "ran_as": ran_as(study, folder, label),
            "dimension_counts": {},
        }
        for mode in study.config(label).modes:
            recs = [r for r in d.runs if r["mode"] == mode and "sv_h" in r]
            if recs:
                entry["dimension_counts"][mode] = {
                    f"{t:g}": float(np.median([dimension_count(r["sv_h"], t) for r in recs])) for t in THRESHOLDS
                }
                entry["dimension_counts"][mode]["p"] = (
                    float(np.median([dimension_count(r["sv_p"], 0.1) for r in recs]))
                    if all("sv_p" in r for r in recs)
                    else None
                )
                entry["dimension_counts"][mode]["runs_each"] = {
                    f"{t:g}": [dimension_count(r["sv_h"], t) for r in recs] for t in THRESHOLDS
                }
                for key in ESTIMATES + SCALES:
                    v = [value(r, key, d.shapes) for r in recs]
                    if all(np.isfinite(v)):
                        entry["dimension_counts"][mode][key] = float(np.median(v))
        versions = {m.get("skdim") for run in (d.shapes or {}).values() for m in run.values() if m.get("skdim")}
        if versions:
            entry["skdim"] = sorted(versions)
        settings[label] = entry

    per_run = Analysis({}, {}, data).per_run
    made = {
        "medians": tables.medians(data),
        "within_registered": tables.within(confirm, True, list(study.settings)),
        "within_explored": tables.within(explore, False, list(study.settings)),
    }
    made |= {name: tables.named(name, data, per_run) for name in study.tables}
    out = {
        "study": study.name,
        "description": study.description,
        "alpha": inference.ALPHA,
        "level": inference.LEVEL,
        "registration": reg,
        "settings": settings,
        "claims": confirm,
        "explore": explore,
        "family_size": sum(t.get("p") is not None for t in confirm),
        "tables": {name: found for name, (found, _) in made.items()},
    }
    return Analysis(out, {name: lines for name, (_, lines) in made.items()}, data)

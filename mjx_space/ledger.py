"""A sweep's ledger, checkpoints/'s JSON files: meta.json (the sweep's identity: its experiment, config, seed and the
sources of its plugins and body files) and the finished runs' records (runs.json, and runs_group_G.json of the groups
trained as tasks of their own). No JAX: a report reads it without Orbax (`checkpoints` is the Orbax store beside it)."""

from __future__ import annotations

import json
from pathlib import Path

from mjx_space.config import ConfigError, recorded_config
from mjx_space.files import atomic_write

GROUP_RUNS = "runs_group_{}.json"


def finished_runs(root: Path) -> list[dict]:
    """A checkpoints folder's finished run records: runs.json's, and those of groups trained as tasks of their own
    (runs_group_G.json, `Checkpoints.save_group_finished`), each (run, mode) once."""
    path = Path(root) / "runs.json"
    runs = json.loads(path.read_text()) if path.exists() else []
    seen = {(r["run"], r["mode"]) for r in runs}
    for part in sorted(Path(root).glob(GROUP_RUNS.format("*"))):
        extra = [r for r in json.loads(part.read_text())["runs"] if (r["run"], r["mode"]) not in seen]
        runs += extra
        seen |= {(r["run"], r["mode"]) for r in extra}
    return runs


class Ledger:
    """The JSON files of a sweep's `checkpoints/` folder; `main` is whether this process writes them (the main one)."""

    def __init__(self, root: Path, identity: dict, main: bool = True):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self.identity = identity
        self.main = main

    def check_identity(self) -> None:
        """Refuse checkpoints of another sweep; record this one's identity."""
        path = self.root / "meta.json"
        if path.exists():
            old = json.loads(path.read_text())
            if isinstance(old.get("config"), dict):
                try:  # keys added since these checkpoints were written take the values they had then
                    old["config"] = recorded_config(old["config"])
                except ConfigError:
                    pass
            if "sources" in self.identity and "sources" in old and old["sources"] != self.identity["sources"]:
                changed = [
                    name
                    for kind in self.identity["sources"]
                    for name, sha in self.identity["sources"][kind].items()
                    if old["sources"].get(kind, {}).get(name) != sha
                ]
                raise ConfigError(
                    f"{self.root}: {', '.join(changed) or 'a source'} changed since these checkpoints were written "
                    "(its sha256 differs): resuming would mix two versions; use another --out or drop --resume"
                )
            old.setdefault("sources", self.identity.get("sources"))
            if old.get("sources") is None:
                old.pop("sources", None)
            if old != self.identity:
                raise ConfigError(
                    f"{self.root}: these checkpoints are of another sweep "
                    "(experiment/config/seed differ); use another --out or drop --resume"
                )
        if self.main:
            atomic_write(path, json.dumps(self.identity, indent=1))

    def finished(self) -> list[dict]:
        """The records of the runs finished so far (`finished_runs`)."""
        return finished_runs(self.root)

    def group_timings(self) -> dict[str, float]:
        """The data, train and metric seconds of the groups trained as tasks of their own, summed."""
        out = {"data": 0.0, "train": 0.0, "metric": 0.0}
        for part in self.root.glob(GROUP_RUNS.format("*")):
            for k, v in json.loads(part.read_text()).get("timings", {}).items():
                out[k] = out.get(k, 0.0) + v
        return out

    def save_finished(self, runs: list[dict]) -> None:
        if self.main:
            atomic_write(self.root / "runs.json", json.dumps(runs))

    def save_group_finished(self, group: int, runs: list[dict], timings: dict[str, float]) -> None:
        """One group's records, trained as a task of its own (a file per group: tasks of one sweep never write the same
        file)."""
        if self.main:
            atomic_write(self.root / GROUP_RUNS.format(group), json.dumps({"runs": runs, "timings": timings}))

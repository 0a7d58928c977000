"""Checkpoints of a sweep: Orbax states of the group in training, the finished runs and the sweep's identity."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any, Callable

import jax
import orbax.checkpoint as ocp

from mjx_space.config import ConfigError, make_config, upgrade_recorded
from mjx_space.devices import is_main
from mjx_space.files import atomic_write

STEP = 1_000_000  # a checkpoint's step is group * STEP + epochs done


class Checkpoints:
    """The folder `checkpoints/` of a sweep: meta.json (identity), runs.json (finished runs), state/ (Orbax)."""

    def __init__(self, root: Path, identity: dict):
        self.root = root
        self.root.mkdir(parents=True, exist_ok=True)
        self.identity = identity
        self.manager = ocp.CheckpointManager(
            (root / "state").resolve(), options=ocp.CheckpointManagerOptions(max_to_keep=2, create=True)
        )

    def check_identity(self) -> None:
        """Refuse checkpoints of another sweep; record this one's identity."""
        path = self.root / "meta.json"
        if path.exists():
            old = json.loads(path.read_text())
            if isinstance(old.get("config"), dict):
                try:  # keys added since these checkpoints were written take the values they had then
                    old["config"] = make_config(upgrade_recorded(old["config"])).to_dict()
                except ConfigError:
                    pass
            if old != self.identity:
                raise ConfigError(f"{self.root}: these checkpoints are of another sweep "
                                  f"(experiment/config/seed differ); use another --out or drop --resume")
        if is_main():
            atomic_write(path, json.dumps(self.identity, indent=1))

    def finished(self) -> list[dict]:
        """The records of the runs finished so far."""
        path = self.root / "runs.json"
        return json.loads(path.read_text()) if path.exists() else []

    def save_finished(self, runs: list[dict]) -> None:
        if is_main():
            atomic_write(self.root / "runs.json", json.dumps(runs))

    def save(self, group: int, epoch: int, state: Any) -> None:
        self.manager.save(group * STEP + epoch, args=ocp.args.StandardSave(state))
        self.manager.wait_until_finished()

    def restore_newest(self, group: int, like: Any, log: Callable[[str], None]) -> tuple[int, Any]:
        """(epochs done, state) of the group's newest readable checkpoint, or (0, like) if it has none.

        An unreadable one (a crash while writing, a truncated file) is reported in one line, moved
        aside into checkpoints/damaged/ (kept, not deleted) and the next older one tried; if the
        group has checkpoints but none is readable, ConfigError.
        """
        steps = sorted((s for s in self.manager.all_steps() if s // STEP == group), reverse=True)
        abstract = jax.tree.map(
            lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=x.sharding) if isinstance(x, jax.Array) else x, like
        )
        for k, step in enumerate(steps):
            try:
                return step % STEP, self.manager.restore(step, args=ocp.args.StandardRestore(abstract))
            except Exception as e:  # Orbax raises many kinds for damaged files
                older = f"trying epoch {steps[k + 1] % STEP}" if k + 1 < len(steps) else "no older one"
                aside = self.root / "damaged" / str(step)
                log(f"resume: the checkpoint of group {group} at epoch {step % STEP} is unreadable "
                    f"({type(e).__name__}); kept in {aside}; {older}")
                if is_main():
                    aside.parent.mkdir(exist_ok=True)
                    shutil.rmtree(aside, ignore_errors=True)
                    shutil.move(str(self.root / "state" / str(step)), aside)
                self.manager.reload()
        if steps:
            raise ConfigError(f"{self.root / 'state'}: no readable checkpoint of the unfinished group {group}; delete "
                              "that folder to train it again from its start (finished runs are kept)")
        return 0, like

    def close(self) -> None:
        self.manager.close()

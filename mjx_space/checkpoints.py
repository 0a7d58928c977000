"""A sweep's Orbax store: the state of each group in training, in checkpoints/state/group_G/ (the sweep's identity and
finished runs beside it are `ledger`'s)."""

from __future__ import annotations

import errno
import gc
import logging
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

import jax
import orbax.checkpoint as ocp

from mjx_space.config import ConfigError
from mjx_space.devices import is_main
from mjx_space.files import held_stderr, os_error

LEGACY_STEP = 1_000_000  # earlier versions kept every group in one folder, step = group * LEGACY_STEP + epochs
SAVE_MARGIN = 1.2  # room asked for a checkpoint over its arrays' bytes (on disk it took 0.91 of them for smoke)
DAMAGED = (OSError, ValueError, KeyError)  # what Orbax and tensorstore raise for a truncated, missing or garbled file


class _Abandoned(logging.Filter):
    """Drops asyncio's "exception was never retrieved" records of a failed save, which the sweep has reported in one
    line."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "never retrieved" not in record.getMessage()


def _quiet_asyncio() -> None:
    log = logging.getLogger("asyncio")
    if not any(isinstance(f, _Abandoned) for f in log.filters):
        log.addFilter(_Abandoned())


class CheckpointMismatch(ConfigError):
    """A readable checkpoint whose state does not have the structure this code trains (nothing is changed)."""


def _layout(tree: Any) -> dict[str, tuple]:
    """Every leaf of a state or of Orbax's metadata of one, by its path: (shape, dtype)."""

    def name(path) -> str:
        return "/".join(str(next((getattr(k, a) for a in ("key", "name", "idx") if hasattr(k, a)), k)) for k in path)

    return {name(path): (tuple(x.shape), str(x.dtype)) for path, x in jax.tree_util.tree_flatten_with_path(tree)[0]}


def _differences(on_disk: dict[str, tuple], expected: dict[str, tuple], most: int = 3) -> str:
    """What differs between two layouts, in a few words (empty when they agree)."""
    words = [f"{k} missing" for k in expected if k not in on_disk][:most]
    words += [f"{k} not expected" for k in on_disk if k not in expected][:most]
    words += [
        f"{k} is {on_disk[k]}, expected {expected[k]}" for k in expected if k in on_disk and on_disk[k] != expected[k]
    ][:most]
    return "; ".join(words[:most]) + (" ..." if len(words) > most else "")


class Checkpoints:
    """The Orbax states of a sweep's groups, `state/group_G/` in its `checkpoints/` folder, a save a new folder renamed
    into place; an earlier version's single-folder layout adopted on opening."""

    def __init__(self, root: Path):
        self.root = Path(root)
        self.root.mkdir(parents=True, exist_ok=True)
        self._managers: dict[int, ocp.CheckpointManager] = {}
        self._adopt_legacy()

    def _adopt_legacy(self) -> None:
        """Move an earlier version's steps (state/<group * LEGACY_STEP + epoch>) into state/group_G/<epoch>."""
        state = self.root / "state"
        if not is_main() or not state.is_dir():
            return
        for d in sorted(state.iterdir()):
            if d.is_dir() and d.name.isdigit():
                group, epoch = divmod(int(d.name), LEGACY_STEP)
                (state / f"group_{group}").mkdir(exist_ok=True)
                shutil.move(str(d), state / f"group_{group}" / str(epoch))

    def _manager(self, group: int) -> ocp.CheckpointManager:
        if group not in self._managers:
            self._managers[group] = ocp.CheckpointManager(
                (self.root / "state" / f"group_{group}").resolve(),
                options=ocp.CheckpointManagerOptions(max_to_keep=2, create=True),
                item_handlers=ocp.StandardCheckpointHandler(),
            )
        return self._managers[group]

    def save(self, group: int, epoch: int, state: Any) -> None:
        """The group's state after `epoch` epochs; Orbax writes a new folder and renames it, so the previous one stays
        whole.

        A disk without room for it is an OSError (ENOSPC) before anything is written; a save that fails anyway (the disk
        filled meanwhile, the folder became read-only or vanished) is the OSError behind it, with Orbax's threads
        stopped and their messages dropped, and the unfinished folder left as Orbax's temporary one, which a resume
        ignores."""
        need = SAVE_MARGIN * sum(x.nbytes for x in jax.tree.leaves(state) if hasattr(x, "nbytes"))
        free = shutil.disk_usage(self.root).free
        if free < need:
            raise OSError(
                errno.ENOSPC,
                f"{os.strerror(errno.ENOSPC)}: a checkpoint needs about {need / 1e6:.0f} MB, "
                f"{free / 1e6:.0f} MB are free",
            )
        with held_stderr() as held:
            try:
                manager = self._manager(group)
                manager.save(epoch, args=ocp.args.StandardSave(state))
                manager.wait_until_finished()
            except Exception as e:
                cause = os_error(e)
                if cause is None:
                    raise
                held.keep = False
                self._drop(group)
                _quiet_asyncio()
                gc.collect()  # Orbax's abandoned futures report their errors when collected: here, while stderr is held
                raise cause from None

    def _drop(self, group: int) -> None:
        """Stop a group's manager after a failed save, quietly: its threads end, nothing more is written."""
        manager = self._managers.pop(group, None)
        if manager is not None:
            try:
                manager.close()
            except Exception:  # noqa: BLE001 - the save's own error is the one reported
                pass

    def _set_aside(self, group: int, epoch: int, error: Exception, older: str, log: Callable[[str], None]) -> None:
        aside = self.root / "damaged" / f"group_{group}_epoch_{epoch}"
        log(
            f"resume: the checkpoint of group {group} at epoch {epoch} is unreadable ({type(error).__name__}); "
            f"kept in {aside}; {older}"
        )
        if is_main():
            aside.parent.mkdir(exist_ok=True)
            shutil.rmtree(aside, ignore_errors=True)
            shutil.move(str(self.root / "state" / f"group_{group}" / str(epoch)), aside)
        self._manager(group).reload()

    def restore_newest(self, group: int, like: Any, log: Callable[[str], None]) -> tuple[int, Any]:
        """(epochs done, state) of the group's newest readable checkpoint, or (0, like) if it has none.

        An unreadable one (a crash while writing, a truncated file) is reported in one line, moved
        aside into checkpoints/damaged/ (kept, not deleted) and the next older one tried; if the
        group has checkpoints but none is readable, ConfigError. A readable one whose structure is
        not `like`'s (written by other code) is CheckpointMismatch, naming what differs, with
        nothing moved or deleted.
        """
        manager = self._manager(group)
        steps = sorted(manager.all_steps(), reverse=True)
        expected = _layout(like)
        abstract = jax.tree.map(
            lambda x: jax.ShapeDtypeStruct(x.shape, x.dtype, sharding=x.sharding) if isinstance(x, jax.Array) else x,
            like,
        )
        for k, epoch in enumerate(steps):
            older = f"trying epoch {steps[k + 1]}" if k + 1 < len(steps) else "no older one"
            try:
                metadata = manager.item_metadata(epoch)
                if metadata is None:  # Orbax could not read which handler wrote it
                    raise ValueError("no readable metadata")
                on_disk = _layout(metadata.tree)
            except DAMAGED as e:
                self._set_aside(group, epoch, e, older, log)
                continue
            if differ := _differences(on_disk, expected):
                raise CheckpointMismatch(
                    f"{self.root / 'state' / f'group_{group}' / str(epoch)}: this checkpoint's state is not the one"
                    f" this code trains ({differ}); nothing was changed: resume with the version that wrote it, or use"
                    " another --out"
                )
            try:
                return epoch, manager.restore(epoch, args=ocp.args.StandardRestore(abstract))
            except DAMAGED as e:
                self._set_aside(group, epoch, e, older, log)
        if steps:
            raise ConfigError(
                f"{self.root / 'state' / f'group_{group}'}: no readable checkpoint of the unfinished group "
                f"{group}; delete that folder to train it again from its start (finished runs are kept)"
            )
        return 0, like

    def close(self) -> None:
        for manager in self._managers.values():
            manager.close()

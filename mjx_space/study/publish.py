"""A running study's finished settings copied into the folder that is committed (`--publish FROM`): each setting whose
sweep and published runs are complete, without its checkpoints, and the registration, so that losing the machine the
study runs on loses no finished setting."""

from __future__ import annotations

import filecmp
import shutil
from pathlib import Path

from mjx_space.config import ConfigError
from mjx_space.files import atomic_write
from mjx_space.shape import RUNS_H
from mjx_space.study.registration import REGISTRATION, check_owner, read_registration, state
from mjx_space.study.spec import Study

LEFT_BEHIND = ("checkpoints", ".sweep.lock")  # the running sweep's own state: large, and of no use to a reader


def complete(study: Study, source: Path, label: str) -> bool:
    """Whether a setting of source is finished for a reader: its results (of the entry's config) and its runs' h."""
    return state(study, source, label) == "finished" and (source / label / RUNS_H).exists()


def check_registrations(study: Study, source: Path, folder: Path) -> dict:
    """Source's registration, after checking that it is this study's and that folder's, if any, is an earlier copy of
    it (the same first run, its claims a prefix: a registration only grows); ConfigError in one line otherwise."""
    reg = read_registration(source)
    if reg is None:
        raise ConfigError(f"--publish {source}: no {REGISTRATION} there: not a study's folder (or nothing ran yet)")
    check_owner(study, source)
    check_owner(study, folder)
    old = read_registration(folder)
    if old is not None:
        if old["first_run_at"] != reg["first_run_at"]:
            raise ConfigError(
                f"{folder}: its registration is of another run of '{study.name}' (first run at {old['first_run_at']},"
                f" {source}'s at {reg['first_run_at']}): publish into another --out"
            )
        if [c["sha256"] for c in old["claims"]] != [c["sha256"] for c in reg["claims"][: len(old["claims"])]]:
            raise ConfigError(f"{folder}: its registration has claims that {source}'s lacks: they are not one record")
    return reg


def publish(study: Study, source: Path, folder: Path) -> list[str]:
    """Copy each complete setting of source into folder (new ones whole, through a temporary folder renamed into
    place; one published before left as it is) and source's registration; the labels copied. A setting already in
    folder with other results is refused before anything is copied, naming it: a published setting is never
    overwritten."""
    source, folder = Path(source), Path(folder)
    if not source.is_dir():
        raise ConfigError(f"--publish {source}: no such folder")
    if source.resolve() == folder.resolve():
        raise ConfigError(f"--publish {source}: the same folder as --out; give the folder the study runs into")
    check_registrations(study, source, folder)
    reg_text = (source / REGISTRATION).read_text()
    ready = [label for label in study.settings if complete(study, source, label)]
    if not ready:
        raise ConfigError(f"--publish {source}: no setting of study '{study.name}' has finished there yet")
    for label in ready:
        src, dst = source / label, folder / label
        if dst.exists() and not (
            (dst / "results.json").is_file() and filecmp.cmp(src / "results.json", dst / "results.json", shallow=False)
        ):
            raise ConfigError(f"{dst}: holds other results than {src}: a published setting is not overwritten")
    copied = [label for label in ready if not (folder / label).exists()]
    for label in copied:
        tmp = folder / f".{label}.publishing"
        shutil.rmtree(tmp, ignore_errors=True)
        shutil.copytree(source / label, tmp, ignore=shutil.ignore_patterns(*LEFT_BEHIND))
        tmp.rename(folder / label)
    atomic_write(folder / REGISTRATION, reg_text)
    return copied

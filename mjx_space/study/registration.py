"""A study's folder: its registration (the claims and each setting's start, written before any data of it exists) and
the state of each setting's sweep there."""

from __future__ import annotations

import json
from datetime import UTC, datetime
from pathlib import Path

from mjx_space.config import ConfigError, differences
from mjx_space.files import atomic_write
from mjx_space.study.spec import Claim, Study

REGISTRATION = "registration.json"


def now() -> str:
    """UTC now, to the second, ISO 8601."""
    return datetime.now(UTC).replace(microsecond=0).isoformat()


def read_registration(folder: Path) -> dict | None:
    """A study folder's registration, or None before its first run."""
    path = Path(folder) / REGISTRATION
    return json.loads(path.read_text()) if path.exists() else None


def register(study: Study, folder: Path, labels: list[str] | tuple[str, ...] = ()) -> dict:
    """Write the study's claims (text and hash) into its folder before its first run, and the time each of labels
    starts; a later call appends the claims added or changed since, each with its time, so the report can tell them
    apart."""
    folder = Path(folder)
    reg = read_registration(folder)
    stamp = now()
    if reg is None:
        reg = {"study": study.name, "first_run_at": stamp, "started": {}, "claims": []}
    hashes = {c["sha256"] for c in reg["claims"]}
    added = [c for c in study.claims if c.sha256 not in hashes]
    reg["claims"] += [
        {
            "label": c.label,
            **c.as_dict(),
            **({"why": c.why} if c.why else {}),
            "sha256": c.sha256,
            "registered_at": stamp,
        }
        for c in added
    ]
    new = [label for label in labels if label not in reg.setdefault("started", {})]
    reg["started"].update({label: stamp for label in new})
    if added or new or not (folder / REGISTRATION).exists():
        folder.mkdir(parents=True, exist_ok=True)
        atomic_write(folder / REGISTRATION, json.dumps(reg, indent=1) + "\n")
    return reg


def check_owner(study: Study, folder: Path) -> None:
    """ConfigError (one line) where the folder's registration is another study's: a study's folder belongs to it."""
    reg = read_registration(folder)
    if reg is not None and reg.get("study") != study.name:
        raise ConfigError(
            f"{folder}: its registration is study '{reg.get('study')}''s, not '{study.name}''s: a study's folder "
            "belongs to its study; give this one another --out"
        )


def registered_claims(reg: dict | None) -> list[Claim]:
    """Every claim of a registration as it was registered (appended ones too), each once, in their order."""
    out, seen = [], set()
    for e in (reg or {}).get("claims", []):
        if e["sha256"] in seen:
            continue
        seen.add(e["sha256"])
        a, b = e["a"].rpartition("/"), e["b"].rpartition("/")
        bounds = tuple(e["bounds"]) if e.get("bounds") else None
        series = tuple(tuple(s.rsplit("/", 1)) for s in e.get("series", ()))
        claim = Claim(
            e["measure"],
            (a[0], a[2]),
            (b[0], b[2]),
            e["direction"],
            e.get("margin"),
            e.get("text", ""),
            bounds,
            measure_b=e.get("measure_b"),
            series=series,
            trend=e.get("trend"),
        )
        out.append(claim)
    return out


def registration_status(claim: Claim, reg: dict | None) -> tuple[bool, str]:
    """Whether a claim counts as registered (confirmatory): registered before the later of its two settings started
    (before any data of that side existed); and the words the report gives: when, or why not."""
    if reg is None:
        return False, "exploratory: no registration in the study's folder"
    entries = [e for e in reg["claims"] if e["sha256"] == claim.sha256]
    if not entries:
        same = [e for e in reg["claims"] if e["label"] == claim.label]
        return False, f"exploratory: {'changed since its registration' if same else 'not in the registration'}"
    e = entries[0]
    started = reg.get("started", {})
    labels = {claim.a[0], claim.b[0]} | {label for label, _ in claim.series}
    starts = [started.get(label, reg["first_run_at"] if not started else None) for label in sorted(labels)]
    start = None if None in starts else max(starts)
    when = e["registered_at"][:10] + (f" ({e['evidence'].split(':')[0]})" if e.get("evidence") else "")
    if start is not None and e["registered_at"] > start:
        return False, f"exploratory: registered {when}, after its settings had started ({start})"
    return True, f"registered {when}"


def backfill(
    study: Study, folder: Path, registered: dict[str, tuple[str, str]], started: dict[str, tuple[str, str]], note: str
) -> dict:
    """The registration of a study that ran before this tool, from the record git keeps: each claim's time and evidence
    by its `text` (registered[text] = (ISO time, evidence)), each setting's start (started[label] = (ISO time,
    evidence)), and a note saying how it was made; the report prints the evidence beside each claim."""
    reg = {
        "study": study.name,
        "backfilled": note,
        "first_run_at": min(t for t, _ in started.values()),
        "started": {k: t for k, (t, _) in started.items()},
        "started_evidence": {k: e for k, (_, e) in started.items()},
        "claims": [
            {
                "label": c.label,
                **c.as_dict(),
                "sha256": c.sha256,
                "registered_at": registered[c.text][0],
                "evidence": registered[c.text][1],
            }
            for c in study.claims
        ],
    }
    atomic_write(Path(folder) / REGISTRATION, json.dumps(reg, indent=1) + "\n")
    return reg


def state(study: Study, folder: Path, label: str) -> str:
    """'finished', 'unfinished' (checkpoints, no results), 'new'; ConfigError if the folder holds another config's
    sweep."""
    sub = folder / label
    res_path, meta = sub / "results.json", sub / "checkpoints" / "meta.json"
    if res_path.exists():
        res = json.loads(res_path.read_text())
        diff = sorted(differences(res["config"], study.config(label)))
        if diff or res.get("seed", 0) != study.settings[label].seed:
            raise ConfigError(
                f"{sub}: holds the results of another config (differs in {', '.join((diff or ['seed'])[:4])}): "
                "move it away, or use another --out"
            )
        return "finished"
    if not meta.exists():
        return "new"
    ran = json.loads(meta.read_text())
    diff = sorted(differences(ran["config"], study.config(label))) if isinstance(ran.get("config"), dict) else []
    if diff or ran.get("seed", 0) != study.settings[label].seed:
        raise ConfigError(
            f"{sub}: holds the checkpoints of another config (differs in {', '.join((diff or ['seed'])[:4])}): "
            "move it away, or use another --out"
        )
    return "unfinished"

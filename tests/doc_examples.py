"""The examples of docs/extending.md: the files of examples/ copied into a folder, each command of the page run there.

    python tests/doc_examples.py [--page docs/extending.md] [--write]

A fenced block ```LANG file=NAME shows examples/NAME (the two must be the same), ```bash a command to run in that folder
(each one independently), ```text output=NAME what the command whose --out is out_NAME prints on stdout (the log goes to
stderr), its wall time left out. Without --write it runs every example and says whether the output blocks still match
(digits aside); with --write it fills them with what ran here. tests/test_extending.py uses `examples`, `folder`, `run`
and `matches`."""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

FENCE = re.compile(r"^```(\w+)([^\n]*)\n(.*?)^```", re.M | re.S)
DIGITS = re.compile(r"\d+(\.\d+)?(e[-+]?\d+)?")


def examples(page: str) -> tuple[dict[str, str], list[str], dict[str, str]]:
    """The page's files {name: text}, its commands, and its recorded outputs {name: text}."""
    files, commands, outputs = {}, [], {}
    for lang, info, body in FENCE.findall(page):
        attrs = dict(a.split("=", 1) for a in info.split() if "=" in a)
        if "file" in attrs:
            files[attrs["file"]] = body
        elif lang == "bash" and "mjx_space.sweep --config" in body:
            commands.append(body.strip())
        elif "output" in attrs:
            outputs[attrs["output"]] = body
    return files, commands, outputs


FOLDER = Path(__file__).parents[1] / "examples"


def folder() -> dict[str, str]:
    """The files of examples/ {name: text}: the plugins and their YAML."""
    return {f.name: f.read_text() for f in sorted(FOLDER.iterdir()) if f.suffix in (".py", ".yaml")}


def run(files: dict[str, str], command: str, folder: Path) -> str:
    """Write the files into folder, run the command there; its stdout but the wall time (ValueError if it fails)."""
    for name, text in files.items():
        (folder / name).write_text(text)
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(filter(None, [str(Path(__file__).parents[1]), os.environ.get("PYTHONPATH")])),
    }
    argv = command.split()
    argv[0] = sys.executable if argv[0] == "python" else argv[0]
    proc = subprocess.run(argv, cwd=folder, env=env, capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        raise ValueError(f"{command}: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    return "\n".join(line for line in proc.stdout.splitlines() if not line.startswith("wall time")) + "\n"


def name_of(command: str) -> str:
    """The example's name: its --out without out_."""
    return command.split("--out ")[1].split()[0].removeprefix("out_")


def matches(recorded: str, printed: str) -> bool:
    """Whether two outputs are the same lines, digits aside."""
    return DIGITS.sub("#", recorded).split() == DIGITS.sub("#", printed).split()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--page", type=Path, default=Path("docs/extending.md"))
    parser.add_argument("--write", action="store_true", help="fill the page's output blocks with what ran here")
    args = parser.parse_args(argv)
    page = args.page.read_text()
    shown, commands, outputs = examples(page)
    files = folder()
    stale = sum(files.get(name) != text for name, text in shown.items())
    for name in (n for n, text in shown.items() if files.get(n) != text):
        print(f"{name}: the page's file is not examples/{name}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        for command in commands:
            name = name_of(command)
            printed = run(files, command, Path(tmp))
            if args.write:
                page = re.sub(
                    rf"(```text output={name}\n).*?(^```)",
                    lambda m: m.group(1) + printed + m.group(2),
                    page,
                    flags=re.M | re.S,
                )
            ok = matches(outputs.get(name, ""), printed)
            stale += not ok
            print(f"{name}: {'as recorded' if ok else 'differs from the page'}", flush=True)
    if args.write:
        args.page.write_text(page)
    return 1 if stale and not args.write else 0


if __name__ == "__main__":
    sys.exit(main())

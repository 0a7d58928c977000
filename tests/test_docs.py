"""The README and docs/ name files that exist: every image and link target, and every backticked repository path."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
TOP = ("mjx_space/", "docs/", "results/", "tests/", "notebooks/", ".ci/", "examples/")


def named_paths(page: Path) -> list[tuple[str, Path]]:
    """(as written, resolved) for the page's markdown links and images, and backticked paths under the repository's
    folders."""
    text = page.read_text()
    out = []
    for target in re.findall(r"\]\(([^)#\s]+)", text):
        if "://" not in target:
            out.append((target, (page.parent / target).resolve()))
    for code in re.findall(r"`([^`\s]+)`", text):
        path = code.rstrip(".,:;")
        if path.startswith(TOP) and "*" not in path and "<" not in path and "NAME" not in path:
            out.append((path, ROOT / path))
    return out


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_named_path_exists(page):
    missing = [written for written, path in named_paths(page) if not path.exists()]
    assert not missing, f"{page.relative_to(ROOT)} names paths that do not exist: {missing}"


@pytest.mark.slow
def test_the_readmes_python_example_runs_and_prints_d_per_mode(tmp_path):
    """The README's Python example (under 15 lines, the package's public API only) runs as written: D0 and D10 per mode,
    then D0 and D10 of nominal's h computed again by the metric itself, the same numbers."""
    import subprocess
    import sys

    text = (ROOT / "README.md").read_text()
    code = text.split("## From Python", 1)[1].split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) < 15
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    lines = done.stdout.strip().splitlines()
    assert [line.split(":")[0] for line in lines[:3]] == ["nominal", "static", "dynamic"]
    d0, d10 = (float(x) for x in lines[3].strip("[]").split())
    assert lines[0] == f"nominal: D0 {d0:.4f}, D10 {d10:.4f}"
    # what the README says it prints: D0 and D10 per mode within the smoke regression's bounds between CPUs (1.5%, 6%:
    # 2 to 5 times the largest difference measured between the two CPUs we know, tests/test_sweep.py's TRAINED_REL)
    said = text.split("It prints `nominal:", 1)[1].split("(two AVX2", 1)[0]
    shown = [float(x) for x in re.findall(r"D(?:0|10) (\d\.\d+)", said)]
    got = [float(x) for line in lines[:3] for x in re.findall(r"D(?:0|10) (\d\.\d+)", line)]
    assert len(shown) == len(got) == 6
    for i, (a, b) in enumerate(zip(shown, got)):
        assert abs(a - b) <= (0.015 if i % 2 == 0 else 0.06) * b, (shown, got)

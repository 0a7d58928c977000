"""The house's rules, as CI checks them: no import cycle and no upward import (import-linter's contracts in
pyproject.toml), and the package, tests and examples clean under ruff's linter and formatter."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
SOURCES = ["mjx_space", "tests", "examples"]


def _tool(name: str) -> str:
    """The command installed beside this Python (the test extra installs both), else on PATH."""
    here = Path(sys.executable).parent / name
    found = str(here) if here.exists() else shutil.which(name)
    if found is None:
        pytest.fail(f"{name} is not installed: pip install -e '.[test]'")
    return found


def test_no_import_cycle_and_no_upward_import():
    r = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert "3 kept, 0 broken" in r.stdout


def test_an_upward_import_breaks_the_contract(tmp_path):
    """The contract is not vacuous: the schema importing the worlds (the cycle of an earlier version) is refused."""
    copy = tmp_path / "house"
    shutil.copytree(ROOT / "mjx_space", copy / "mjx_space", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(ROOT / "pyproject.toml", copy / "pyproject.toml")
    config = copy / "mjx_space" / "config.py"
    config.write_text(
        config.read_text()
        + "\n\ndef _world(name):\n    from mjx_space.builtin_worlds import world\n\n    return world(name)\n"
    )
    env = {"PYTHONPATH": str(copy), "PATH": str(Path(sys.executable).parent)}
    r = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=copy, capture_output=True, text=True, env=env)
    assert r.returncode == 1, r.stdout[-2000:]
    assert "mjx_space.config -> mjx_space.builtin_worlds" in r.stdout


def test_ruff_lint_and_format_are_clean():
    ruff = _tool("ruff")
    lint = subprocess.run([ruff, "check", *SOURCES], cwd=ROOT, capture_output=True, text=True)
    assert lint.returncode == 0, lint.stdout[-3000:]
    fmt = subprocess.run([ruff, "format", "--check", *SOURCES], cwd=ROOT, capture_output=True, text=True)
    assert fmt.returncode == 0, fmt.stdout[-3000:]


LAZY = {
    ("mjx_space/similarity.py", "dcor"): "its import compiles numba functions for about 15 s",
    ("mjx_space/study/__main__.py", "mjx_space.study"): "Dask's distributed is an optional extra",
    ("mjx_space/plugins.py", "mjx_space.plugins"): "`python -m mjx_space.plugins` runs the imported registry's main",
}


def test_imports_are_at_the_top_of_modules_but_the_named_exceptions():
    """Every import of the package sits at its module's top (or under TYPE_CHECKING), but those in LAZY, each with its
    reason; `__init__` loads its API lazily by design."""
    import ast

    found = set()
    for path in sorted((ROOT / "mjx_space").rglob("*.py")):
        if path.name == "__init__.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.If)) and not (
                isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            ):
                for inner in ast.walk(node):
                    if isinstance(inner, (ast.Import, ast.ImportFrom)):
                        name = inner.module if isinstance(inner, ast.ImportFrom) else inner.names[0].name
                        found.add((str(path.relative_to(ROOT)), name))
    assert found == set(LAZY)


@pytest.mark.slow
def test_the_sweeps_path_imports_none_of_the_studies_heavy_libraries():
    """Modules are split by their heavy dependencies: a sweep imports none of scikit-dimension, scikit-learn, dcor."""
    code = "import sys, mjx_space.sweep; print(sorted(m for m in ('skdim', 'sklearn', 'dcor') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"

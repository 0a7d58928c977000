"""Bring your own: every example of docs/extending.md runs and prints what the page says; bad plugins are refused."""

import hashlib
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import procrustes as scipy_procrustes

from mjx_space.plugins import PluginError, register
from mjx_space.sweep import main

ROOT = Path(__file__).parents[1]
spec = importlib.util.spec_from_file_location("doc_examples", ROOT / "scripts" / "doc_examples.py")
doc_examples = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doc_examples)
FILES, COMMANDS, OUTPUTS = doc_examples.examples((ROOT / "docs" / "extending.md").read_text())


def test_the_page_has_an_example_of_each_extension_point():
    assert {doc_examples.name_of(c) for c in COMMANDS} == set(OUTPUTS) == {"wide", "walk", "depth", "procrustes"}
    assert {"wide_net.py", "walk.py", "depth.py", "procrustes.py"} <= set(FILES)


@pytest.mark.slow
@pytest.mark.parametrize("command", COMMANDS, ids=doc_examples.name_of)
def test_every_example_runs_and_prints_what_the_page_shows(tmp_path, command):
    printed = doc_examples.run(FILES, command, tmp_path)
    name = doc_examples.name_of(command)
    assert doc_examples.matches(OUTPUTS[name], printed), printed
    res = json.loads((tmp_path / f"out_{name}" / "results.json").read_text())
    (plugin,) = res["plugins"]
    assert plugin["sha256"] == hashlib.sha256((tmp_path / plugin["plugin"]).read_bytes()).hexdigest()


def test_the_procrustes_example_is_scipys_disparity():
    namespace = {}
    exec(compile(FILES["procrustes.py"], "procrustes.py", "exec"), namespace)
    rng = np.random.default_rng(0)
    for _ in range(3):
        p = rng.normal(size=(200, 2))
        h = np.concatenate([p @ rng.normal(size=(2, 2)), 0.1 * rng.normal(size=(200, 1))], 1) + rng.normal(size=(200, 3))
        got = float(namespace["procrustes"](h.astype(np.float32), p.astype(np.float32), None)["procrustes"])
        _, _, want = scipy_procrustes(np.concatenate([p, np.zeros((200, 1))], 1), h)
        assert got == pytest.approx(want, rel=1e-4)


BAD = {
    "raises.py": "raise RuntimeError('no GPU here')\n",
    "flat_net.py": (
        "import flax.linen as nn\nimport jax.numpy as jnp\nfrom mjx_space.model import Network\nfrom mjx_space.plugins import register\n"
        "class Flat(nn.Module):\n    dim_s: int\n    def setup(self):\n        self.e, self.p = nn.Dense(2), nn.Dense(self.dim_s)\n"
        "    def encode(self, m):\n        return self.e(m)\n    def __call__(self, m_t, s_t, m_tp1):\n        return self.p(jnp.concatenate([self.encode(m_t), s_t], -1))\n"
        "register('network', 'flat')(Network(lambda cfg, body, dim_s, precision: Flat(dim_s)))\n"),
    "vector.py": ("import jax.numpy as jnp\nfrom mjx_space.plugins import register\n"
                  "@register('measure', 'vector')\ndef vector(h, p, m):\n    return {'vector': h.mean(0)}\n"),
    "raw_flax.py": ("import flax.linen as nn\nfrom mjx_space.plugins import register\n"
                    "@register('network', 'raw')\nclass Raw(nn.Module):\n    @nn.compact\n    def __call__(self, m_t, s_t, m_tp1):\n"
                    "        return nn.Dense(s_t.shape[-1])(s_t)\n"),
    "taken.py": ("from mjx_space.plugins import register\n@register('measure', 'taken')\ndef taken(h, p, m):\n    return {'D0': h.sum()}\n"),
    "floaty.py": ("import jax.numpy as jnp\nfrom mjx_space.plugins import register\nfrom mjx_space.room import sample_room\n"
                  "from mjx_space.worlds import World\n"
                  "register('world', 'floaty')(World(lambda key, spec: sample_room(key), lambda env, pose, r: jnp.zeros(pose.xy.shape[:-1] + (r, r, 3))))\n"),
    "far.py": ("import jax\nfrom mjx_space.explore import Moves\nfrom mjx_space.plugins import register\n"
               "@register('exploration', 'far')\ndef far(key, n, spec):\n"
               "    return Moves(jax.random.uniform(key, (2, n, 4), minval=-1, maxval=1), jax.numpy.full((2, n, 2), 20.0))\n"),
    "short.py": ("import jax\nfrom mjx_space.explore import Moves\nfrom mjx_space.plugins import register\n"
                 "@register('exploration', 'short')\ndef short(key, n, spec):\n"
                 "    return Moves(jax.random.uniform(key, (2, n, 3)), jax.numpy.zeros((2, n, 2)))\n"),
}


@pytest.mark.parametrize("keys, needle", [
    ("plugins: [missing.py]", "plugins: missing.py: no such file"),
    ("plugins: [raises.py]", "plugins: raises.py: cannot import it (RuntimeError: no GPU here)"),
    ("plugins: [no_such_module_here]", "cannot import it (ModuleNotFoundError"),
    ("network: wider", "no network named 'wider'"),
    ("modes: [nominal, wander]", "no exploration named 'wander'"),
    ("plugins: [flat_net.py]\n    network: flat", "network 'flat': encode: gives (4, 2) float32, expected (4, 3) float"),
    ("plugins: [vector.py]\n    measures: [vector]", "measure 'vector': 'vector': gives (3,) float32, expected () float"),
    ("plugins: [taken.py]\n    measures: [taken]", "measure 'taken': the name 'D0' is taken"),
    ("plugins: [raw_flax.py]\n    network: raw", "network 'raw': registered a Raw, expected a mjx_space.model.Network"),
    ("plugins: [floaty.py]\n    world: floaty", "world 'floaty': sense: gives (4, 16, 16, 3) float32, expected (4, 16, 16, 3) uint8"),
    ("plugins: [short.py]\n    modes: [short]", "exploration 'short': m: gives (2, 4, 3) float32, expected (2, 4, 4) float32"),
    ("plugins: [far.py]\n    modes: [far]", "exploration 'far': moves the base 20.00 m from the room's centre in x or y; a base must stay within +-1.5 m"),
])
def test_bad_plugins_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch, keys, needle):
    monkeypatch.chdir(tmp_path)
    for name, text in BAD.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "e.yaml").write_text(f"experiments:\n  tiny:\n    {keys}\n    n_runs: 1\n    n_rooms: 1\n    n_transitions: 64\n"
                                     "    n_epochs: 1\n    batch_size: 32\n    grid_n: 3\n")
    code = main(["--experiment", "tiny", "--config", "e.yaml", "--out", "out", "--no-progress"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and needle in err, err
    assert not (tmp_path / "out").exists()


def test_a_taken_name_is_refused_and_the_same_component_may_register_again():
    def nominal(key, n, spec):
        return None

    with pytest.raises(PluginError, match="'nominal' is a built-in exploration's name: give yours another"):
        register("exploration", "nominal")(nominal)
    with pytest.raises(PluginError, match="kind must be one of"):
        register("sensor", "x")
    twice = register("measure", "twice_registered")

    def twice_registered(h, p, m):
        return {}

    assert twice(twice_registered) is twice_registered and register("measure", "twice_registered")(twice_registered)


def test_the_notebooks_plugins_are_the_pages():
    """docs/extending/ (the files notebooks/03_extending.ipynb's sweeps ran) holds the page's plugins, unchanged."""
    for name in ("wide_net.py", "procrustes.py"):
        assert (ROOT / "docs" / "extending" / name).read_text() == FILES[name]


def test_a_measure_is_checked_on_the_grids_size_and_a_nan_is_written_as_null(tmp_path, capsys, monkeypatch):
    """A k-nearest-neighbour measure (k = 8) needs more than a handful of states: the pre-check traces it on the grid's 81;
    a measure that gives NaN is recorded as null (strict JSON) and the sweep says so in one warning line."""
    import json

    monkeypatch.chdir(tmp_path)
    (tmp_path / "knn.py").write_text(
        "import jax, jax.numpy as jnp\nfrom mjx_space.plugins import register\n@register('measure', 'knn8')\ndef knn8(h, p, m):\n"
        "    d = jnp.sum((h[:, None] - h[None]) ** 2, -1)\n    near = -jax.lax.top_k(-d, 9)[0][:, 1:]\n"
        "    return {'knn8': jnp.mean(near), 'always_nan': jnp.nan * jnp.sum(h)}\n")
    (tmp_path / "e.yaml").write_text("experiments:\n  tiny:\n    plugins: [knn.py]\n    measures: [knn8]\n    n_runs: 1\n    n_rooms: 1\n"
                                     "    n_transitions: 64\n    n_epochs: 1\n    batch_size: 32\n    grid_n: 3\n    modes: [nominal]\n")
    assert main(["--experiment", "tiny", "--config", "e.yaml", "--out", "out", "--no-progress"]) == 0
    text = (tmp_path / "out" / "results.json").read_text()
    rec = json.loads(text, parse_constant=lambda c: pytest.fail(f"results.json holds {c}"))["runs"][0]
    assert rec["always_nan"] is None and rec["knn8"] > 0
    assert "warning: 1 recorded numbers are not finite, written as null: always_nan (run 0, nominal)" in capsys.readouterr().err


def test_python_m_plugins_lists_every_component_with_its_doc(tmp_path):
    import subprocess
    import sys

    (tmp_path / "spread.py").write_text("from mjx_space.plugins import register\n@register('measure', 'spread')\n"
                                        "def spread(h, p, m):\n    \"\"\"The mean spread of h's coordinates.\"\"\"\n"
                                        "    return {'spread': h.std(0).mean()}\n")
    run = lambda *a: subprocess.run([sys.executable, "-m", "mjx_space.plugins", *a], cwd=tmp_path, capture_output=True,
                                    text=True, timeout=120)
    done = run("spread.py")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "network:" and lines[1].split()[0] == "predictor" and "[built-in]" in lines[1]
    assert {"nominal", "static", "dynamic", "room", "ether", "spread"} <= {line.split()[0] for line in lines if line.startswith("  ")}
    assert any(line.split()[0] == "spread" and "The mean spread of h's coordinates." in line for line in lines)
    missing = run("nothere.py")
    assert missing.returncode == 2 and missing.stderr.strip() == "error: plugins: nothere.py: no such file"


def test_a_failure_inside_a_run_is_one_line_and_traceback_shows_it(tmp_path, capsys, monkeypatch):
    import mjx_space.sweep as sweep

    def fails(*_, **__):
        raise RuntimeError("a plugin's world broke at run time\nsecond line")

    monkeypatch.setattr(sweep, "run_sweep", fails)
    args = ["--experiment", "smoke", "--out", str(tmp_path / "out"), "--no-progress"]
    assert main(args) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: RuntimeError: a plugin's world broke at run time (")
    assert "--traceback shows where" in err
    with pytest.raises(RuntimeError, match="broke at run time"):
        main(args + ["--traceback"])

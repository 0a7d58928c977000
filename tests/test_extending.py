"""Bring your own: every example in examples/ runs and prints what docs/extending.md says, the page shows the folder's
files, mypy checks a plugin against the protocols; bad plugins are refused."""

import hashlib
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial import procrustes as scipy_procrustes

from mjx_space.plugins import PluginError, register
from mjx_space.sweep import main

ROOT = Path(__file__).parents[1]
spec = importlib.util.spec_from_file_location("doc_examples", ROOT / "tests" / "doc_examples.py")
doc_examples = importlib.util.module_from_spec(spec)
spec.loader.exec_module(doc_examples)
SHOWN, COMMANDS, OUTPUTS = doc_examples.examples((ROOT / "docs" / "extending.md").read_text())
FILES = doc_examples.folder()


def test_the_page_has_an_example_of_each_extension_point_and_shows_the_folders_files():
    assert (
        {doc_examples.name_of(c) for c in COMMANDS}
        == set(OUTPUTS)
        == {"wide", "walk", "depth", "procrustes", "template"}
    )
    assert {"wide_net.py", "walk.py", "depth.py", "procrustes.py"} <= set(SHOWN)
    assert {name: FILES.get(name) for name in SHOWN} == SHOWN
    assert set(FILES) == set(SHOWN) | {"template.py", "template.yaml"}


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
        h = np.concatenate([p @ rng.normal(size=(2, 2)), 0.1 * rng.normal(size=(200, 1))], 1) + rng.normal(
            size=(200, 3)
        )
        got = float(namespace["procrustes"](h.astype(np.float32), p.astype(np.float32), None)["procrustes"])
        _, _, want = scipy_procrustes(np.concatenate([p, np.zeros((200, 1))], 1), h)
        assert got == pytest.approx(want, rel=1e-4)


def _template():
    """examples/template.py imported as a module of its own (its components registered once per test session)."""
    spec = importlib.util.spec_from_file_location("examples_template", ROOT / "examples" / "template.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("examples_template", module)
    spec.loader.exec_module(sys.modules["examples_template"])
    return sys.modules["examples_template"]


@pytest.mark.slow
def test_the_templates_measure_is_the_pearson_r_of_scipys_pairwise_distances_and_its_world_is_the_rooms_grey():
    import jax
    from scipy.spatial.distance import pdist
    from scipy.stats import pearsonr

    from mjx_space.camera import render
    from mjx_space.room import sample_room

    template = _template()
    rng = np.random.default_rng(1)
    for _ in range(3):
        p = rng.uniform(-1, 1, size=(60, 2))
        h = np.concatenate([p @ rng.normal(size=(2, 2)), rng.normal(size=(60, 1))], 1)
        got = float(template.my_measure(h.astype(np.float32), p.astype(np.float32), None)["distance_r"])
        assert got == pytest.approx(pearsonr(pdist(h), pdist(p))[0], abs=1e-5)
    room, eyes = sample_room(jax.random.key(3)), rng.uniform(-1, 1, size=(5, 2)).astype(np.float32)
    rgb = np.asarray(render(room, eyes, resolution=8)).astype(np.float64)
    grey = np.asarray(template.grey(room, eyes, 8))
    assert grey.shape == (5, 8, 8, 1) and grey.dtype == np.uint8
    assert np.abs(grey[..., 0] - rgb.mean(-1)).max() <= 0.5 + 1e-4


@pytest.mark.slow
def test_mypy_checks_a_plugin_against_the_protocols(tmp_path):
    """The examples pass mypy; a measure without grid_m and an exploration whose n is named otherwise do not."""
    import os
    import subprocess
    import sys

    pytest.importorskip("mypy")
    (tmp_path / "wrong.py").write_text(
        "import jax\nimport jax.numpy as jnp\nfrom mjx_space.explore import Moves\nfrom mjx_space.plugins import"
        " register\n\n\n@register('measure', 'spread')\ndef spread(h: jax.Array, p: jax.Array) -> dict[str,"
        " jax.Array]:\n    return {'spread': h.std()}\n\n\n@register('exploration', 'walk2')\ndef walk2(key: jax.Array,"
        " size: int, spec) -> Moves:\n    return Moves(jnp.zeros((2, size, 4)), jnp.zeros((2, size, 2)))\n"
    )
    files = [str(ROOT / "examples" / name) for name in FILES if name.endswith(".py")] + [str(tmp_path / "wrong.py")]
    env = {**os.environ, "MYPYPATH": str(ROOT)}
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "mypy",
            "--follow-imports=silent",
            "--ignore-missing-imports",
            "--no-error-summary",
            "--cache-dir",
            str(tmp_path / "cache"),
            *files,
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    errors = [line for line in done.stdout.splitlines() if ": error:" in line]
    assert [(Path(e.split(":")[0]).name, int(e.split(":")[1])) for e in errors] == [
        ("wrong.py", 7),
        ("wrong.py", 12),
    ], done.stdout


BAD = {
    "raises.py": "raise RuntimeError('no GPU here')\n",
    "flat_net.py": (
        "import flax.linen as nn\nimport jax.numpy as jnp\nfrom mjx_space.model import Network\nfrom mjx_space.plugins"
        " import register\nclass Flat(nn.Module):\n    dim_s: int\n    def setup(self):\n        self.e, self.p ="
        " nn.Dense(2), nn.Dense(self.dim_s)\n    def encode(self, m):\n        return self.e(m)\n    def __call__(self,"
        " m_t, s_t, m_tp1):\n        return self.p(jnp.concatenate([self.encode(m_t), s_t], -1))\nregister('network',"
        " 'flat')(Network(lambda cfg, body, dim_s, precision: Flat(dim_s)))\n"
    ),
    "vector.py": (
        "import jax.numpy as jnp\nfrom mjx_space.plugins import register\n"
        "@register('measure', 'vector')\ndef vector(h, p, m):\n    return {'vector': h.mean(0)}\n"
    ),
    "raw_flax.py": (
        "import flax.linen as nn\nfrom mjx_space.plugins import register\n@register('network', 'raw')\nclass"
        " Raw(nn.Module):\n    @nn.compact\n    def __call__(self, m_t, s_t, m_tp1):\n        return"
        " nn.Dense(s_t.shape[-1])(s_t)\n"
    ),
    "taken.py": (
        "from mjx_space.plugins import register\n@register('measure', 'taken')\ndef taken(h, p, m):\n    return {'D0':"
        " h.sum()}\n"
    ),
    "floaty.py": (
        "import jax.numpy as jnp\nfrom mjx_space.plugins import register\nfrom mjx_space.room import sample_room\nfrom"
        " mjx_space.types import World\nregister('world', 'floaty')(World(lambda key, spec: sample_room(key), lambda"
        " env, pose, r: jnp.zeros(pose.xy.shape[:-1] + (r, r, 3))))\n"
    ),
    "fixed_net.py": (
        "import flax.linen as nn\nimport jax.numpy as jnp\nfrom mjx_space.model import Network\nfrom mjx_space.plugins"
        " import register\nclass Fixed(nn.Module):\n    dim_s: int\n    def setup(self):\n        self.e, self.p ="
        " nn.Dense(3), nn.Dense(self.dim_s)\n    def encode(self, m):\n        return self.e(m)\n    def __call__(self,"
        " m_t, s_t, m_tp1):\n        return self.p(jnp.concatenate([self.encode(m_t), s_t], -1)).reshape(4, -1,"
        " self.dim_s).mean(1)\nregister('network', 'fixed')(Network(lambda cfg, body, dim_s, precision:"
        " Fixed(dim_s)))\n"
    ),
    "far.py": (
        "import jax\nfrom mjx_space.explore import Moves\nfrom mjx_space.plugins import register\n"
        "@register('exploration', 'far')\ndef far(key, n, spec):\n"
        "    return Moves(jax.random.uniform(key, (2, n, 4), minval=-1, maxval=1), jax.numpy.full((2, n, 2), 20.0))\n"
    ),
    "short.py": (
        "import jax\nfrom mjx_space.explore import Moves\nfrom mjx_space.plugins import register\n"
        "@register('exploration', 'short')\ndef short(key, n, spec):\n"
        "    return Moves(jax.random.uniform(key, (2, n, 3)), jax.numpy.zeros((2, n, 2)))\n"
    ),
}


@pytest.mark.parametrize(
    "keys, needle",
    [
        ("plugins: [missing.py]", "plugins: missing.py: no such file"),
        ("plugins: [raises.py]", "plugins: raises.py: cannot import it (RuntimeError: no GPU here)"),
        ("plugins: [no_such_module_here]", "cannot import it (ModuleNotFoundError"),
        ("network: wider", "no network named 'wider'"),
        ("modes: [nominal, wander]", "no exploration named 'wander'"),
        (
            "plugins: [flat_net.py]\n    network: flat",
            "network 'flat': encode (a batch of 32): gives (32, 2) float32, expected (32, 3) float",
        ),
        (
            "plugins: [vector.py]\n    measures: [vector]",
            "measure 'vector': 'vector': gives (3,) float32, expected () float",
        ),
        ("plugins: [taken.py]\n    measures: [taken]", "measure 'taken': the name 'D0' is taken"),
        (
            "plugins: [raw_flax.py]\n    network: raw",
            "network 'raw': registered a Raw, expected a mjx_space.types.Network",
        ),
        (
            "plugins: [floaty.py]\n    world: floaty",
            "world 'floaty': sense: gives (2, 64, 16, 16, 3) float32, expected (2, 64, 16, 16, 3) uint8",
        ),
        (
            "plugins: [short.py]\n    modes: [short]",
            "exploration 'short': m: gives (2, 64, 3) float32, expected (2, 64, 4) float32",
        ),
        (
            "plugins: [fixed_net.py]\n    network: fixed",
            (
                "network 'fixed': its prediction of s_t+1 (a batch of 32): gives (4, 768) float32, expected (32, 768)"
                " float"
            ),
        ),
        (
            "plugins: [far.py]\n    modes: [far]",
            (
                "exploration 'far': moves the base 20.00 m from the room's centre in x or y; a base must stay within"
                " +-1.5 m"
            ),
        ),
    ],
)
def test_bad_plugins_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch, keys, needle):
    monkeypatch.chdir(tmp_path)
    for name, text in BAD.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "e.yaml").write_text(
        f"experiments:\n  tiny:\n    {keys}\n    n_runs: 1\n    n_rooms: 1\n    n_transitions: 64\n"
        "    n_epochs: 1\n    batch_size: 32\n    grid_n: 3\n"
    )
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


@pytest.mark.slow
def test_a_measure_is_checked_on_the_grids_size_and_a_nan_is_written_as_null(tmp_path, capsys, monkeypatch):
    """A k-nearest-neighbour measure (k = 8) needs more than a handful of states: the pre-check traces it on the grid's
    81; a measure that gives NaN is recorded as null (strict JSON) and the sweep says so in one warning line."""
    import json

    monkeypatch.chdir(tmp_path)
    (tmp_path / "knn.py").write_text(
        "import jax, jax.numpy as jnp\nfrom mjx_space.plugins import register\n@register('measure', 'knn8')\ndef"
        " knn8(h, p, m):\n    d = jnp.sum((h[:, None] - h[None]) ** 2, -1)\n    near = -jax.lax.top_k(-d, 9)[0][:,"
        " 1:]\n    return {'knn8': jnp.mean(near), 'always_nan': jnp.nan * jnp.sum(h)}\n"
    )
    (tmp_path / "e.yaml").write_text(
        "experiments:\n  tiny:\n    plugins: [knn.py]\n    measures: [knn8]\n    n_runs: 1\n    n_rooms: 1\n"
        "    n_transitions: 64\n    n_epochs: 1\n    batch_size: 32\n    grid_n: 3\n    modes: [nominal]\n"
    )
    assert main(["--experiment", "tiny", "--config", "e.yaml", "--out", "out", "--no-progress"]) == 0
    text = (tmp_path / "out" / "results.json").read_text()
    rec = json.loads(text, parse_constant=lambda c: pytest.fail(f"results.json holds {c}"))["runs"][0]
    assert rec["always_nan"] is None and rec["knn8"] > 0
    assert (
        "warning: 1 recorded numbers are not finite, written as null: always_nan (run 0, nominal)"
        in capsys.readouterr().err
    )


@pytest.mark.slow
def test_python_m_plugins_lists_every_component_with_its_doc(tmp_path):
    import subprocess
    import sys

    (tmp_path / "spread.py").write_text(
        "from mjx_space.plugins import register\n@register('measure', 'spread')\n"
        'def spread(h, p, m):\n    """The mean spread of h\'s coordinates."""\n'
        "    return {'spread': h.std(0).mean()}\n"
    )
    run = lambda *a: subprocess.run(
        [sys.executable, "-m", "mjx_space.plugins", *a], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    done = run("spread.py")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "network:" and lines[1].split()[0] == "predictor" and "[built-in]" in lines[1]
    assert {"nominal", "static", "dynamic", "room", "ether", "spread"} <= {
        line.split()[0] for line in lines if line.startswith("  ")
    }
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


def _installed_package(root: Path, broken: bool = False) -> None:
    """A plugin as pip installs it: a module and its dist-info, whose entry point (group mjx_space.plugins) names it."""
    (root / "mylab_plugins").mkdir()
    (root / "mylab_plugins" / "__init__.py").write_text(
        "raise ImportError('needs mylab-core')\n"
        if broken
        else (
            "from mjx_space.plugins import register\n@register('measure', 'mylab_spread')\ndef mylab_spread(h, p, m):\n"
            '    """The mean spread of h\'s coordinates (from an installed package)."""\n    return'
            " {'mylab_spread': h.std(0).mean()}\n"
        )
    )
    info = root / "mylab_plugins-0.3.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: mylab-plugins\nVersion: 0.3\n")
    (info / "entry_points.txt").write_text("[mjx_space.plugins]\nmylab = mylab_plugins\n")


@pytest.mark.slow
def test_a_plugin_installed_as_a_package_is_found_by_its_entry_point_and_recorded(tmp_path):
    """No `plugins:` key: the sweep finds the measure through the entry point, results.json records the package and its
    source's sha256, and `python -m mjx_space.plugins` lists it as installed (fresh processes: the registry is per
    process)."""
    import os
    import subprocess
    import sys

    site = tmp_path / "site"
    site.mkdir()
    _installed_package(site)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), str(ROOT)])}
    (tmp_path / "e.yaml").write_text(
        "experiments:\n  tiny:\n    measures: [mylab_spread]\n    n_runs: 1\n    n_rooms: 1\n"
        "    n_transitions: 64\n    n_epochs: 1\n    batch_size: 32\n    grid_n: 3\n    modes: [nominal]\n"
    )
    run = lambda *a: subprocess.run(
        [sys.executable, "-m", *a], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600
    )
    done = run("mjx_space.sweep", "--config", "e.yaml", "--experiment", "tiny", "--out", "out", "--no-progress")
    assert done.returncode == 0, done.stderr
    res = json.loads((tmp_path / "out" / "results.json").read_text())
    source = site / "mylab_plugins" / "__init__.py"
    assert res["plugins"] == [
        {
            "plugin": "mylab = mylab_plugins",
            "package": "mylab-plugins 0.3",
            "file": str(source),
            "sha256": hashlib.sha256(source.read_bytes()).hexdigest(),
        }
    ]
    assert res["runs"][0]["mylab_spread"] > 0
    listed = run("mjx_space.plugins")
    assert listed.returncode == 0, listed.stderr
    line = next(x for x in listed.stdout.splitlines() if x.split()[0] == "mylab_spread")
    assert "from an installed package" in line and "[installed: mylab-plugins 0.3, " in line


def test_an_installed_plugin_that_cannot_import_is_one_line_naming_its_package(tmp_path):
    import os
    import subprocess
    import sys

    _installed_package(tmp_path, broken=True)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT)])}
    done = subprocess.run(
        [sys.executable, "-m", "mjx_space.plugins"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )
    assert (
        done.returncode == 2
        and done.stderr.strip()
        == "error: installed plugin 'mylab' (mylab-plugins 0.3, entry point group mjx_space.plugins): cannot import"
        " mylab_plugins (ImportError: needs mylab-core); fix or uninstall that package"
    ), done.stderr


@pytest.mark.slow
def test_the_listing_shows_a_loaded_plugins_doc_and_its_file(tmp_path):
    """`python -m mjx_space.plugins FILE`: a component of the file with its own docstring's first paragraph, one without
    with the file's, each beside the file it came from (not the import machinery's module name)."""
    plugin = tmp_path / "mine.py"
    plugin.write_text(
        '"""Measures of my lab:\nspread and more."""\nfrom mjx_space.plugins import register\n'
        "@register('measure', 'bare')\ndef bare(h, p, m):\n    return {'bare': h.sum()}\n"
        "@register('measure', 'told')\ndef told(h, p, m):\n    '''h's total.'''\n    return {'told': h.sum()}\n"
    )
    done = subprocess.run([sys.executable, "-m", "mjx_space.plugins", str(plugin)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    rows = {line.split()[0]: line for line in done.stdout.splitlines() if line.startswith("  ")}
    assert "Measures of my lab: spread and more." in rows["bare"] and f"[plugin: {plugin}]" in rows["bare"]
    assert "h's total." in rows["told"] and f"[plugin: {plugin}]" in rows["told"]
    assert "Procedural rooms" in rows["room"] and "[built-in]" in rows["room"]

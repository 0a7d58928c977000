"""Bad configurations: one clear line on stderr naming the key, exit code 2, nothing written."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from mjx_space.config import Config, ConfigError, make_config
from mjx_space.experiments import load_config
from mjx_space.sweep import main

GOOD = """
experiments:
  tiny:
    n_runs: 1
    n_epochs: 1
"""


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "exp.yaml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "body, needle",
    [
        ("experiments:\n  tiny:\n    n_epoch: 3\n", "n_epoch"),
        ("experiments:\n  tiny:\n    n_epochs: three\n", "n_epochs"),
        ("experiments:\n  tiny:\n    n_epochs: 2.5\n", "n_epochs"),
        ("experiments:\n  tiny:\n    n_epochs: true\n", "n_epochs"),
        ("experiments:\n  tiny:\n    lr: -1\n", "lr"),
        ("experiments:\n  tiny:\n    lr_final_ratio: 2\n", "lr_final_ratio"),
        ("experiments:\n  tiny:\n    modes: [nominal, hopping]\n", "modes"),
        ("experiments:\n  tiny:\n    modes: []\n", "modes"),
        ("experiments:\n  tiny:\n    activation: tanh\n", "activation"),
        ("experiments:\n  tiny:\n    precision: float16\n", "precision"),
        ("experiments:\n  tiny:\n    resolution: 0\n", "resolution"),
        ("experiments:\n  tiny:\n    init: xavier\n", "init"),
        ("experiments:\n  tiny:\n    motor_input: 6d\n", "motor_input"),
        ("experiments:\n  tiny:\n    static_base: 0\n", "static_base"),
        ("experiments:\n  tiny:\n    look: stripes\n", "look"),
        ("experiments:\n  tiny:\n    noise_motor: -0.1\n", "noise_motor"),
        ("experiments:\n  tiny:\n    n_joints: 0\n", "n_joints"),
        ("experiments:\n  tiny:\n    n_joints: 2.5\n", "n_joints"),
        ("experiments:\n  tiny:\n    n_distractors: -1\n", "n_distractors"),
        ("experiments:\n  tiny:\n    camera_yaw: free\n", "camera_yaw"),
        ("experiments:\n  tiny:\n    world: void\n", "world"),
        ("experiments:\n  tiny:\n    turn_base: maybe\n", "turn_base"),
        ("experiments:\n  tiny:\n    arm: up\n", "arm"),
        ("experiments:\n  tiny:\n    lift: 0.5\n", "lift"),
        ("experiments:\n  tiny:\n    arm: vertical\n    lift: 0.2\n", "a lift only on the planar arm"),
        ("experiments:\n  tiny:\n    arm: vertical\n    camera_yaw: motor\n", "camera_yaw motor"),
        ("experiments:\n  tiny:\n    hop_z: -1\n", "hop_z"),
        ("experiments:\n  tiny:\n    body: {mjcf: a.xml, sensor: s}\n", "body.joints"),
        ("experiments:\n  tiny:\n    body: {mjcf: a.xml, sensor: s, joints: [j], colour: red}\n", "body.colour"),
        (
            "experiments:\n  tiny:\n    body: {mjcf: a.xml, sensor: s, joints: [j], ranges: [[0, 1], [0, 1]]}\n",
            "2 ranges for 1 joints",
        ),
        ("experiments:\n  tiny:\n    noise_sensor: loud\n", "noise_sensor"),
        ("experiments:\n  tiny:\n    batch_size: 100000\n    n_rooms: 1\n    n_transitions: 10\n", "batch_size"),
        ("experiments:\n  tiny: [1, 2]\n", "tiny"),
        ("experiments: {tiny: {n_runs: 1}\n", "malformed YAML"),
        ("runs: 3\n", "experiments"),
        ("defaults: {n_runs: 0}\nexperiments:\n  tiny: {}\n", "n_runs"),
    ],
)
def test_bad_config_one_line_exit_2_nothing_written(tmp_path, capsys, body, needle):
    out = tmp_path / "out"
    code = main(["--experiment", "tiny", "--config", str(write(tmp_path, body)), "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and needle in err and err.startswith("error: ")
    assert not out.exists()


def test_missing_experiment_and_file(tmp_path, capsys):
    path = write(tmp_path, GOOD)
    assert main(["--experiment", "nope", "--config", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "nope" in err and "tiny" in err
    assert main(["--experiment", "tiny", "--config", str(tmp_path / "missing.yaml"), "--out", str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_resume_without_checkpoints(tmp_path, capsys):
    assert (
        main(["--experiment", "tiny", "--config", str(write(tmp_path, GOOD)), "--out", str(tmp_path / "o"), "--resume"])
        == 2
    )
    assert "--resume" in capsys.readouterr().err


@pytest.mark.slow
def test_exit_code_from_the_command_line(tmp_path):
    path = write(tmp_path, "experiments:\n  tiny:\n    n_epoch: 3\n")
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "mjx_space.sweep",
            "--experiment",
            "tiny",
            "--config",
            str(path),
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert [line for line in r.stderr.splitlines() if line.startswith("error:")] == [
        line for line in r.stderr.splitlines() if "n_epoch" in line
    ]


@pytest.mark.slow
def test_shipped_experiments_are_valid():
    from mjx_space.experiments import load_experiments

    names = list(load_experiments())
    assert {"paper", "paper_4d", "medium", "quick", "smoke"} <= set(names)
    for name in names:
        assert isinstance(load_config(name), Config), name
    paper = load_config("paper")
    assert (paper.n_runs, paper.n_rooms, paper.n_transitions, paper.n_epochs, paper.batch_size) == (
        30,
        10,
        10_000,
        50,
        128,
    )
    assert paper.modes == ("nominal", "static", "dynamic")


def test_make_config_types():
    assert make_config({"lr": 1}).lr == 1.0
    with pytest.raises(ConfigError, match="dim_h"):
        make_config({"dim_h": 0})


def test_set_overrides_keys_and_is_validated_the_same_way(tmp_path, capsys):
    from mjx_space.experiments import parse_set

    cfg = load_config("quick", overrides=parse_set(["n_runs=4", "dim_h=4", "modes=[nominal, static]", "lr=1e-3"]))
    assert (cfg.n_runs, cfg.dim_h, cfg.modes, cfg.lr) == (4, 4, ("nominal", "static"), 1e-3)
    assert cfg.n_transitions == load_config("quick").n_transitions
    for bad, needle in (
        (["dim_h=0"], "dim_h"),
        (["n_run=4"], "n_run"),
        (["dim_h"], "KEY=VALUE"),
        (["look=stripes"], "look"),
        (["texture_detail=-1"], "texture_detail"),
        (["shading=flat"], "shading"),
    ):
        out = tmp_path / "o"
        assert main(["--experiment", "smoke", "--out", str(out), "--set", *bad]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith("error: --set") and needle in err
        assert not out.exists()


def test_the_experiments_ship_in_the_package_and_a_local_file_wins(tmp_path, monkeypatch):
    from mjx_space.experiments import PACKAGE_FILE, default_file

    assert PACKAGE_FILE.is_file() and PACKAGE_FILE.parent.name == "mjx_space"
    monkeypatch.chdir(tmp_path)
    assert default_file() == PACKAGE_FILE
    assert load_config("smoke").n_runs == 2
    (tmp_path / "experiments.yaml").write_text("experiments:\n  smoke:\n    n_runs: 5\n")
    assert default_file() == Path("experiments.yaml")
    assert load_config("smoke").n_runs == 5


def test_the_top_level_experiments_file_is_the_packages():
    """./experiments.yaml (what a run from the repository reads) and the package's (what an installed one reads) are one
    file:
    two copies drifted once, and an installed dim_* experiment lost its precision and quick_jaco went missing."""
    from mjx_space.experiments import PACKAGE_FILE

    top = Path(__file__).parents[1] / "experiments.yaml"
    assert top.read_bytes() == PACKAGE_FILE.read_bytes()


@pytest.mark.slow
def test_config_needs_no_jax():
    """In a process where `import jax` fails, every shipped experiment, study setting and grid cell validates
    (`experiments`, `config`), the schedules' phases included."""
    code = (
        "import sys\n"
        "class NoJax:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] in ('jax', 'jaxlib', 'flax', 'mujoco'):\n"
        "            raise ImportError(f'{name} is not installed here')\n"
        "sys.meta_path.insert(0, NoJax())\n"
        "import yaml, mjx_space.experiments as c\n"
        "names = list(c.load_experiments())\n"
        "cfgs = [c.load_config(n) for n in names]\n"
        "for study in yaml.safe_load(c.PACKAGE_FILE.read_text())['studies'].values():\n"
        "    base = study['baseline'] if isinstance(study['baseline'], dict) else {'experiment': study['baseline']}\n"
        "    grid, cells = study.get('grid') or {}, [{}]\n"
        "    for k, vs in (grid.get('cross') or {}).items():\n"
        "        cells = [dict(cell, **{k: v}) for cell in cells for v in vs]\n"
        "    z = grid.get('zip') or {}\n"
        "    rows = [dict(zip(z, vals)) for vals in zip(*z.values())] if z else [{}]\n"
        "    cells = [dict(cell, **row) for cell in cells for row in rows] if grid else []\n"
        "    for over in list((study.get('settings') or {}).values()) + cells:\n"
        "        over = dict(over or {})\n"
        "        name = over.pop('experiment', base['experiment'])\n"
        "        over = {k: v for k, v in over.items() if k not in ('seed', 'n_runs')}\n"
        "        cfgs.append(c.load_config(name, overrides={**base.get('set', {}), **over}))\n"
        "scheduled = [cfg for cfg in cfgs if cfg.schedule]\n"
        "assert scheduled, 'no shipped experiment has a schedule'\n"
        "assert all(len(cfg.phases()) == len(cfg.schedule) for cfg in scheduled)\n"
        "assert not any(m.split('.')[0] in ('jax', 'flax', 'mujoco') for m in sys.modules)\n"
        "print(len(cfgs), len(scheduled))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    n, scheduled = map(int, r.stdout.split())
    assert n > 20 and scheduled >= 1


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["file", "unwritable"])
def test_bad_out_is_one_line_and_exit_2(tmp_path, capsys, kind):
    if kind == "file":
        out = tmp_path / "a_file"
        out.write_text("x")
    else:
        if os.geteuid() == 0:
            out = Path("/proc/mjx_space_out")  # even root cannot create folders there
        else:
            locked = tmp_path / "locked"
            locked.mkdir(mode=0o500)
            out = locked / "out"
    assert (
        main(["--experiment", "tiny", "--config", str(write(tmp_path, GOOD)), "--out", str(out), "--no-progress"]) == 2
    )
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: --out")


def test_a_group_that_does_not_divide_over_the_devices_is_refused(tmp_path, capsys):
    import jax

    if jax.device_count() == 1:
        pytest.skip("every group divides over one device")
    out = tmp_path / "o"
    bad = jax.device_count() + 1
    assert main(["--experiment", "smoke", "--out", str(out), "--set", f"runs_per_step={bad}"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "runs_per_step" in err and "divide" in err
    assert not out.exists()


def test_cpu_devices_below_one_is_refused(tmp_path, capsys):
    from mjx_space.sweep import main

    assert main(["--experiment", "smoke", "--out", str(tmp_path / "x"), "--cpu-devices", "0"]) == 2
    assert "--cpu-devices" in capsys.readouterr().err and not (tmp_path / "x").exists()


@pytest.mark.slow
def test_check_says_a_sweep_can_run_and_writes_nothing(tmp_path):
    import subprocess
    import sys

    ok = subprocess.run(
        [sys.executable, "-m", "mjx_space.sweep", "--experiment", "smoke", "--check", "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert ok.returncode == 0 and ok.stdout.startswith("ok: smoke can run here") and not (tmp_path / "o").exists(), (
        ok.stderr
    )
    bad = subprocess.run(
        [
            sys.executable,
            "-m",
            "mjx_space.sweep",
            "--experiment",
            "smoke",
            "--check",
            "--set",
            "n_rooms=100000000",
            "--out",
            str(tmp_path / "o"),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    err = bad.stderr.strip().splitlines()
    assert bad.returncode == 2 and len(err) == 1 and "memory" in err[0] and not (tmp_path / "o").exists()


def test_an_experiment_extends_another(tmp_path):
    """`extends: smoke` in a user's file is the package's smoke with the keys the experiment changes; they chain; a
    cycle or an unknown base is one line."""
    from mjx_space.experiments import load_config

    path = tmp_path / "mine.yaml"
    path.write_text("experiments:\n  mine: {extends: smoke, dim_h: 4}\n  mine2: {extends: mine, n_runs: 3}\n")
    smoke, mine, mine2 = (
        load_config("smoke").to_dict(),
        load_config("mine", path).to_dict(),
        load_config("mine2", path).to_dict(),
    )
    assert {k for k in mine if mine[k] != smoke[k]} == {"dim_h"}
    assert {k for k in mine2 if mine2[k] != smoke[k]} == {"dim_h", "n_runs"} and mine2["n_runs"] == 3
    for text, needle in (
        ("  a: {extends: b}\n  b: {extends: a}\n", "not a cycle (a -> b -> a)"),
        ("  a: {extends: nothing}\n", "extends 'nothing': no experiment of this file or of the package"),
    ):
        path.write_text("experiments:\n" + text)
        with pytest.raises(ConfigError, match=re.escape(needle)):
            load_config("a", path)


def test_an_extends_cycle_is_the_error_of_its_experiments_only(tmp_path):
    path = tmp_path / "e.yaml"
    path.write_text("experiments:\n  a: {extends: b}\n  b: {extends: a}\n  c: {n_runs: 1, n_epochs: 1}\n")
    assert load_config("c", path).n_runs == 1
    with pytest.raises(ConfigError, match=r"not a cycle \(a -> b -> a\)"):
        load_config("a", path)
    with pytest.raises(ConfigError, match=r"no experiment 'd' \(available: a, b, c\)"):
        load_config("d", path)


def test_a_bad_key_names_the_file_and_line_it_came_from(tmp_path):
    """A misspelt or bad key in a YAML file is reported at its file and line; the same key from --set as --set."""

    from mjx_space.experiments import load_config
    from mjx_space.study.spec import get_study

    path = tmp_path / "my.yaml"
    path.write_text(
        "experiments:\n"
        "  mine:\n"
        "    extends: smoke\n"
        "    dim_h: 3\n"
        "    n_rums: 3\n"
        "  bad:\n"
        "    extends: smoke\n"
        "    dim_h: 0\n"
        "  good:\n"
        "    extends: smoke\n"
        "studies:\n"
        "  s:\n"
        "    baseline: {experiment: good, set: {modes: [nominal]}}\n"
        "    runs: 2\n"
        "    settings:\n"
        "      a: {}\n"
        "      b:\n"
        "        dim_hh: 4\n"
        "    claims:\n"
        "      - {measure: D0, a: b/nominal, b: a/nominal, direction: less}\n"
    )
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(path))}:5: experiment 'mine': unknown key 'n_rums'"):
        load_config("mine", path)
    with pytest.raises(ConfigError, match=rf"^{re.escape(str(path))}:8: experiment 'bad': key 'dim_h' must be"):
        load_config("bad", path)
    with pytest.raises(ConfigError, match=r"^--set: key 'dim_h' must be"):
        load_config("mine", path, {"dim_h": 0, "n_runs": 3})
    with pytest.raises(ConfigError, match=rf"setting 'b': {re.escape(str(path))}:18: an override of experiment"):
        get_study("s", path)

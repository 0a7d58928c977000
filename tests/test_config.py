"""Bad configurations: one clear line on stderr naming the key, exit code 2, nothing written."""

import subprocess
import sys
from pathlib import Path

import pytest

from mjx_space.config import Config, ConfigError, load_config, make_config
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
        ("experiments:\n  tiny:\n    textures: stripes\n", "textures"),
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
    assert main(["--experiment", "tiny", "--config", str(write(tmp_path, GOOD)), "--out", str(tmp_path / "o"), "--resume"]) == 2
    assert "--resume" in capsys.readouterr().err


def test_exit_code_from_the_command_line(tmp_path):
    path = write(tmp_path, "experiments:\n  tiny:\n    n_epoch: 3\n")
    r = subprocess.run([sys.executable, "-m", "mjx_space.sweep", "--experiment", "tiny", "--config", str(path),
                        "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    assert [line for line in r.stderr.splitlines() if line.startswith("error:")] == [
        line for line in r.stderr.splitlines() if "n_epoch" in line]


def test_shipped_experiments_are_valid():
    for name in ("paper", "medium", "quick", "smoke"):
        assert isinstance(load_config(name), Config)
    paper = load_config("paper")
    assert (paper.n_runs, paper.n_rooms, paper.n_transitions, paper.n_epochs, paper.batch_size) == (30, 10, 10_000, 50, 128)
    assert paper.modes == ("nominal", "static", "dynamic")


def test_make_config_types():
    assert make_config({"lr": 1}).lr == 1.0
    with pytest.raises(ConfigError, match="dim_h"):
        make_config({"dim_h": 0})

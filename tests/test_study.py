"""`python -m mjx_space.study`: a bad study is one line and exit 2 before anything runs; claims are registered before
the first run and a claim changed later is exploratory; a study on a local Dask cluster of two single-device worker
processes gives bit for bit the local runner's numbers with one device, a worker killed (SIGKILL) mid-run included."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from toys import TOY

from mjx_space.study import registration, spec
from mjx_space.study.__main__ import main as study_main

TINY = TOY
CLAIMS = [
    {"measure": "D0", "a": "h4/nominal", "b": "default/nominal", "direction": "at_most", "margin": 1.25},
    {"measure": "D0", "setting": "all", "a": "nominal", "b": "dynamic", "direction": "less"},
]


def study_file(tmp_path: Path, **changes) -> Path:
    """A user's experiments file with one tiny study, `demo`, changed by `changes` (None removes a key)."""
    demo = {
        "baseline": "tiny",
        "runs": 2,
        "settings": {"default": {}, "h4": {"dim_h": 4}},
        "claims": CLAIMS,
        "explore": [{"measure": "sv3_sv2", "a": "h4/nominal", "b": "default/nominal", "direction": "greater"}],
    }
    for k, v in changes.items():
        demo.pop(k) if v is None else demo.__setitem__(k, v)
    path = tmp_path / "my.yaml"
    path.write_text(yaml.safe_dump({"experiments": {"tiny": TINY}, "studies": {"demo": demo}}))
    return path


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "mjx_space.study", *args], capture_output=True, text=True, timeout=600)


BAD = [
    (
        {"claims": [{"measure": "D7", "a": "h4/nominal", "b": "default/nominal", "direction": "less"}]},
        "unknown measure 'D7'",
    ),
    (
        {"claims": [{"measure": "D0", "a": "h5/nominal", "b": "default/nominal", "direction": "less"}]},
        "no setting 'h5'",
    ),
    (
        {"claims": [{"measure": "D0", "a": "h4/sideways", "b": "default/nominal", "direction": "less"}]},
        "no mode 'sideways'",
    ),
    (
        {"claims": [{"measure": "D0", "a": "h4/nominal", "b": "default/nominal", "direction": "at_most"}]},
        "needs margin",
    ),
    (
        {"claims": [{"measure": "D0", "a": "h4/nominal", "b": "default/nominal", "direction": "equal"}]},
        "direction must be",
    ),
    ({"claims": [{"measure": "D0", "a": "nominal", "b": "default/nominal", "direction": "less"}]}, "names no setting"),
    ({"settings": {"default": {}, "h4": {"dim_h": 4, "seed": 3}}}, "cannot pair: seed 3"),
    ({"settings": {"default": {}, "h4": {"dim_h": 4, "n_runs": 3}}}, "cannot pair"),
    ({"settings": {"default": {}, "h4": {"dim_hh": 4}}}, "unknown key 'dim_hh'"),
    ({"baseline": "nothing"}, "no experiment 'nothing'"),
    ({"runs": 0}, "runs must be an integer >= 1"),
    ({"claims": None, "explore": None}, "no claims"),
]


@pytest.mark.parametrize("changes, needle", BAD, ids=[b[1] for b in BAD])
def test_a_bad_study_is_one_line_and_nothing_is_written(tmp_path, capsys, changes, needle):
    path = study_file(tmp_path, **changes)
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and needle in err, err
    assert not (tmp_path / "out").exists()


def test_check_passes_every_setting_or_names_the_one_that_fails_and_writes_nothing(tmp_path, capsys):
    path = study_file(tmp_path)
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out"), "--check"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert [line.split(":")[1].strip() for line in out[:2]] == ["default", "h4"] and "nothing was written" in out[-1]
    (tmp_path / "low.xml").write_text(
        '<mujoco><worldbody><body name="b"><joint name="slide" type="slide"/><geom size="0.1"/>'
        '<site name="s"/></body></worldbody></mujoco>'
    )
    low = {
        "mjcf": str(tmp_path / "low.xml"),
        "sensor": "s",
        "joints": ["slide"],
        "ranges": [[-0.1, 0.1]],
        "height": 0.1,
    }
    path = study_file(tmp_path, settings={"default": {}, "h4": {"dim_h": 4, "body": low}})
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out"), "--check"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: setting 'h4': body: ") and "leave the room" in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_check_with_project_times_each_setting_and_adds_up_the_study_writing_nothing(tmp_path, capsys):
    path = study_file(tmp_path)
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out"), "--check", "--project"]) == 0
    out = capsys.readouterr().out.splitlines()
    minutes = []
    for label, line in zip(("default", "h4"), out[:2], strict=True):
        assert line.startswith(f"ok: {label}: ") and "; projected here " in line, line
        minutes.append(float(line.split("; projected here ")[1].split(" min")[0]))
    total = float(out[2].split("projected here: ")[1].split(" min")[0])
    assert total == pytest.approx(sum(minutes), abs=0.11)  # each line and the total rounded to 0.1 min
    assert "nothing was written" in out[-1] and not (tmp_path / "out").exists()
    assert study_main(["demo", "--config", str(path), "--project"]) == 2
    assert capsys.readouterr().err.strip() == "error: --project: only with --check"


@pytest.mark.slow
def test_projection_is_compile_and_each_group_s_data_epochs_and_metric():
    """The projection's total from its stages, as the bench and a study's --check --project print it."""
    from mjx_space.config import make_config
    from mjx_space.projection import project

    cfg = make_config(TINY | {"n_runs": 3, "n_epochs": 4})
    p = project(cfg, log=lambda _: None)
    s, total = p["seconds"], p["projected_s"]["total"]
    want = s["compile"] + p["groups"] * (s["data"] + cfg.n_epochs * s["epoch"] + s["metric"])
    assert total == pytest.approx(want, abs=0.2) and p["groups"] == -(-3 // p["runs_per_group"])


def test_unknown_study_and_setting_are_one_line(tmp_path, capsys):
    path = study_file(tmp_path)
    assert study_main(["nope", "--config", str(path)]) == 2
    assert "no study 'nope' (available: demo)" in capsys.readouterr().err
    assert study_main(["demo", "--config", str(path), "--only", "h9"]) == 2
    assert "--only: no setting 'h9'" in capsys.readouterr().err


@pytest.mark.slow
def test_list_names_every_study_of_the_package():
    out = run("--list")
    assert out.returncode == 0, out.stderr
    names = [line.split(":")[0] for line in out.stdout.splitlines()]
    assert {"dimension", "demo"} - set(names) == {"demo"}  # the package's file has dimension, not the test's demo


def test_setting_all_makes_one_claim_per_setting(tmp_path):
    s = spec.get_study("demo", study_file(tmp_path))
    assert [c.label for c in s.claims] == [
        "D0 h4/nominal <= 1.25 x default/nominal",
        "D0 default/nominal < default/dynamic",
        "D0 h4/nominal < h4/dynamic",
    ]


def test_registration_is_written_once_and_a_changed_claim_is_exploratory(tmp_path):
    path = study_file(tmp_path)
    s = spec.get_study("demo", path)
    reg = registration.register(s, tmp_path / "out", ["default", "h4"])
    assert [c["label"] for c in reg["claims"]] == [c.label for c in s.claims]
    assert all(registration.registration_status(c, reg)[0] for c in s.claims)
    time.sleep(1.1)
    changed = [dict(CLAIMS[0], margin=1.5), CLAIMS[1]]
    s2 = spec.get_study("demo", study_file(tmp_path, claims=changed))
    reg2 = registration.register(s2, tmp_path / "out", ["default"])
    assert reg2["first_run_at"] == reg["first_run_at"] and len(reg2["claims"]) == 4
    ok, why = registration.registration_status(s2.claims[0], reg2)
    assert not ok and "after its settings had started" in why
    ok, why = registration.registration_status(s2.claims[0], reg)
    assert not ok and why == "exploratory: not in the registration"


def test_a_folder_with_another_configs_results_is_refused(tmp_path, capsys):
    path = study_file(tmp_path)
    folder = tmp_path / "out" / "default"
    folder.mkdir(parents=True)
    from mjx_space.config import make_config

    (folder / "results.json").write_text(
        json.dumps({"config": make_config({**TINY, "dim_h": 7}).to_dict(), "seed": 0, "runs": []})
    )
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert (
        "holds the results of another config (differs in dim_h)" in err
        and not (tmp_path / "out" / "registration.json").exists()
    )


def numbers(folder: Path) -> dict:
    """Every number of every run a setting recorded."""
    res = json.loads((folder / "results.json").read_text())
    keep = ("D0", "D10", "losses", "sv_h", "sv_p", "profile")
    return {(r["run"], r["mode"]): {k: r[k] for k in keep} for r in res["runs"]}


@pytest.mark.slow
def test_a_local_cluster_gives_the_local_runners_numbers_even_with_a_worker_killed(tmp_path, capsys):
    """Two settings on a 127.0.0.1 LocalCluster of two single-device worker processes, each group of runs a task of its
    own and each setting's results a task after them; the worker of one setting's group is killed (SIGKILL) after its
    first checkpoint and its task resumes from the checkpoints on the replacement worker."""
    from distributed import Client

    from mjx_space.study.cluster import local_cluster, run_dask
    from mjx_space.study.report import write

    path = study_file(tmp_path)
    local = run("demo", "--config", str(path), "--out", str(tmp_path / "local"), "--cpu-devices", "1", "--no-progress")
    assert local.returncode == 0, local.stderr[-2000:]
    cluster = local_cluster(2)
    try:
        assert cluster.scheduler_address.startswith("tls://127.0.0.1:")
        with Client(cluster) as client:
            killed = {}

            def kill_after_first_checkpoint():
                ckpt = tmp_path / "dask" / "default" / "checkpoints"
                deadline = time.time() + 300
                while time.time() < deadline and not killed:
                    steps = [p for p in ckpt.glob("state/group_*/*") if p.name.isdigit()] if ckpt.exists() else []
                    busy = {
                        w: keys for w, keys in client.processing().items() if any("default" in str(k) for k in keys)
                    }
                    if steps and busy:
                        worker = next(iter(busy))
                        pid = client.run(os.getpid, workers=[worker])[worker]
                        os.kill(pid, signal.SIGKILL)
                        killed["pid"] = pid
                    time.sleep(0.2)

            watcher = threading.Thread(target=kill_after_first_checkpoint, daemon=True)
            watcher.start()
            study = spec.get_study("demo", path)  # in this process: the cluster's TLS credentials are its own
            run_dask(study, tmp_path / "dask", list(study.settings), cluster)
            write(study, tmp_path / "dask")
            watcher.join(5)
    finally:
        cluster.close()
    assert killed, "the worker was never killed: the run finished before its first checkpoint was seen"
    err = capsys.readouterr().err
    assert "one task per group of runs" in err
    assert "s of wall time since the tasks were submitted" in err
    assert "of its tasks' time summed over the workers" in err
    for label in ("default", "h4"):
        assert numbers(tmp_path / "dask" / label) == numbers(tmp_path / "local" / label), label
        groups = sorted(p.name for p in (tmp_path / "dask" / label / "checkpoints").glob("runs_group_*.json"))
        assert groups == ["runs_group_0.json", "runs_group_1.json"], groups  # each group of runs a task of its own
    tests = lambda where: [
        {k: v for k, v in t.items() if k != "registration"}  # noqa: E731
        for t in json.loads((tmp_path / where / "report.json").read_text())["claims"]
    ]
    assert tests("dask") == tests("local")


def committed(name: str) -> dict:
    return json.loads((Path(__file__).parent.parent / "docs" / name).read_text())


@pytest.mark.slow
def test_the_dimension_study_regenerated_gives_the_committed_numbers(tmp_path):
    """The study entry's report, from the committed files alone, gives the medians, ratios, runs its way and raw p that
    the study's first report (dimension.json) gave for the same comparisons; every verdict now comes from Holm's
    adjusted p."""
    import shutil

    from mjx_space.study.analysis import analyse

    shutil.copytree(Path(__file__).parent.parent / "docs" / "dimension", tmp_path / "dimension")
    res = analyse(spec.get_study("dimension"), tmp_path / "dimension").report
    old = committed("dimension/dimension.json")
    by = {t["label"]: t for t in res["claims"] + res["explore"]}
    rel = {"less": "<", "greater": ">"}
    checked = 0
    for name, s in old["settings"].items():
        for t in s["claims"]:
            label = f"{t['measure']} {name}/{t['a']} {rel.get(t['claim'], '?')} {name}/{t['b']}"
            if label in by:
                new = by[label]
                assert (new["median_a"], new["median_b"], new["n_way"]) == pytest.approx(
                    (t["median_a"], t["median_b"], t["n_way"])
                )
                assert new["p"] == pytest.approx(t["p"]), label
                checked += 1
    measures = {
        "sv3 / sv2": "sv3_sv2",
        "dim h (count)": "dim_h_count",
        "dim h (PR)": "dim_h_pr",
        "dim h (affine in p)": "dim_h_affine",
    }
    tables = [
        (f"{measures[what]} {pair.replace(' > ', '/nominal > ')}/nominal", t, 1)
        for key, t in old["third_dimension"].items()
        for pair, what in [key.split(": ")]
    ]
    tables += [
        (f"{m} {a}/{mode} > {b}/{mode}", t, 1)
        for key, t in old["dim_h"].items()
        for pair, what in [key.split(": ")]
        for (a, b), (mode, m) in [(pair.split(" > "), what.split(" "))]
    ]
    for key, t in old["flying"].items():  # "dim_flying > dim_lift: MODE sv3 / sv2", "dim_lift > dim_flying: MODE D0"
        (high, low), (mode, what) = key.split(": ")[0].split(" > "), key.split(": ")[1].split(" ", 1)
        tables.append(
            (f"sv3_sv2 {high}/{mode} > {low}/{mode}", t, 1)
            if what == "sv3 / sv2"
            else (f"{what} {low}/{mode} < {high}/{mode}", t, -1)
        )  # now the flying base's D over the lift's
    assert len(tables) == 28 + 24 + 18  # every row of the first report's third-dimension, dim_h and flying tables
    for label, t, way in tables:
        new = by[label]
        if new["p"] is None:  # every pair tied: not tested now, 1 (or 2^-6 at 6 pairs, ties counted) then
            assert new["verdict"].endswith(f"cannot be shown at {new['n']} pairs") and t["n_way"] == new["n_way"], label
        else:
            assert new["p"] == pytest.approx(t["p"]) and new["ratio"] == pytest.approx(t["ratio"] ** way), label
            assert new["n_way"] == t["n_way"], label
        checked += 1
    for key, t in old["arc"].items():
        pair, what = key.split(": ")
        high, low = pair.split(" > ")
        mode, measure = what.split(" ")
        arc, full = (low, high) if measure in ("D0", "D10") else (high, low)
        label = f"{measure} {arc}/{mode} {'<' if measure in ('D0', 'D10') else '>'} {full}/{mode}"
        assert by[label]["p"] == pytest.approx(t["p"]), label
        checked += 1
    assert checked == 32 + 70 + 9  # the orderings per setting, the three tables, the arc
    assert res["family_size"] == 38 and {t["verdict"] for t in res["claims"]} == {
        "not shown",
        "cannot be shown at 6 pairs",
    }
    smallest = min(t["p_adjusted"] for t in res["claims"] if t["p_adjusted"] is not None)
    assert smallest == pytest.approx(38 * 2.0**-10)
    assert all(t["registration"].startswith("registered 2026-12-1") for t in res["claims"])


@pytest.mark.slow
def test_the_dimension_reports_tables_are_the_first_reports(tmp_path):
    """The first report's (table.md, dimension.json; written by the script this study replaced) height, directions,
    split and circle tables are rows of the study's report verbatim, and its medians per setting are the study's."""
    import shutil

    from mjx_space.study.report import write

    docs = Path(__file__).parent.parent / "docs" / "dimension"
    shutil.copytree(docs, tmp_path / "dimension", ignore=shutil.ignore_patterns("report.*", "study.png", "runs.png"))
    res = write(spec.get_study("dimension"), tmp_path / "dimension")
    report = set((tmp_path / "dimension" / "report.md").read_text().splitlines())
    heads = (
        "| setting | mode | run | R^2 on (x, y)",
        "| setting | mode | direction |",
        "| setting | mode | dim h (count) |",
        "| setting | mode | gap between the ends |",
    )
    rows = 0
    for block in (docs / "table.md").read_text().split("\n\n"):
        if block.startswith(heads):
            body = [line for line in block.splitlines()[2:] if line.startswith("| ")]
            assert body and all(line in report for line in body), block.splitlines()[0]
            rows += len(body)
    assert rows == 21 + 51 + 27 + 24
    for label, s in committed("dimension/dimension.json")["settings"].items():
        for mode, e in s["medians"].items():
            got = res["tables"]["medians"][label][mode]
            assert (got["D0"]["median"], got["D10"]["median"]) == (e["D0"], e["D10"])
            assert [
                got[k] for k in ("sv3_sv2", "dim_h_count", "dim_h_pr", "dim_p_count", "dim_p_pr", "dim_h_is_dim_p")
            ] == pytest.approx(
                [e[k] for k in ("sv3_sv2", "dim_h_count", "dim_h_pr", "dim_p_count", "dim_p_pr", "dim_h_is_dim_p")]
            )


@pytest.mark.slow
def test_the_committed_dimension_report_is_what_the_study_gives_from_its_files(tmp_path):
    import shutil

    from mjx_space.study.report import write

    docs = Path(__file__).parent.parent / "docs" / "dimension"
    shutil.copytree(
        docs, tmp_path / "dimension", ignore=shutil.ignore_patterns("report.md", "report.json", "study.png", "runs.png")
    )
    write(spec.get_study("dimension"), tmp_path / "dimension")
    assert (tmp_path / "dimension" / "report.md").read_text() == (docs / "report.md").read_text()
    assert json.loads((tmp_path / "dimension" / "report.json").read_text()) == json.loads(
        (docs / "report.json").read_text()
    )


def table_rows(path: Path) -> list[list[str]]:
    """The cells of every markdown table row of a committed page."""
    return [
        [c.strip().strip("*") for c in line.strip().strip("|").split("|")]
        for line in path.read_text().splitlines()
        if line.startswith("| ") and not line.startswith("|---")
    ]


def report_of(name: str, folder: str) -> dict:
    from mjx_space.study.analysis import analyse

    res = analyse(spec.get_study(name), Path(__file__).parent.parent / "docs" / folder).report
    return {t["label"]: t for t in res["claims"] + res["explore"]} | {"_": res}


@pytest.mark.slow
def test_the_robustness_study_regenerated_gives_the_committed_numbers():
    by = report_of("robustness", "robustness")
    rel = {"less": "<", "as_low_as": "<= 1.25 x"}
    checked = 0
    for name, entry in committed("robustness/robustness.json").items():
        pose = name.endswith(" (pose)")  # D against the configuration: the variant's D0_pose and D10_pose
        name = name.removesuffix(" (pose)")
        for t in entry.get("tests", []) if name != "defaults" else []:
            new = by[f"{t['measure']}{'_pose' if pose else ''} {name}/{t['a']} {rel[t['claim']]} {name}/{t['b']}"]
            assert new["p"] == pytest.approx(t["p"]) and new["median_a"] == pytest.approx(t["median_a"])
            assert new["ratio"] == pytest.approx(t["ratio"]) and new["n_way"] == t["n_way"]
            checked += 1
    assert (
        checked == 16 * 5 + 2 * 3 * 5
    )  # the turning camera's pose claims recorded twice, in NAME and in "NAME (pose)"
    res = by["_"]
    assert res["family_size"] == 64 and all(t["registration"].startswith("registered") for t in res["claims"])
    assert all(not s["ran_as"] for s in res["settings"].values())  # the entry is what ran


def test_the_ablation_study_regenerated_gives_the_committed_numbers():
    by = report_of("ablation", "ablation")
    names = {
        "defaults (all parts)": "defaults",
        "without look": "no_look",
        "without fine detail": "no_detail",
        "without shading": "no_shading",
        "static base per room": "static_base_room",
        "before: the earlier defaults, every part set back": "before",
    }
    rows = table_rows(Path(__file__).parent.parent / "docs" / "ablation" / "table.md")
    claims = [
        "D0 {s}/nominal < {s}/static",
        "D0 {s}/static < {s}/dynamic",
        "D10 {s}/nominal < {s}/dynamic",
        "D10 {s}/static < {s}/dynamic",
        "D10 {s}/nominal <= 1.25 x {s}/static",
    ]
    checked = 0
    for row in rows:
        if row[0] in names and len(row) == 6 and row[1] != "nominal":  # the claims table: five one-sided p
            for label, p in zip(claims, row[1:]):
                assert f"{by[label.format(s=names[row[0]])]['p']:.2g}" == p, label
                checked += 1
        if row[0] in names and len(row) == 8 and names[row[0]] != "defaults":  # the two-sided p against the defaults
            s, mode = names[row[0]], row[1]
            for measure, p in (("D0", row[3]), ("D10", row[5])):
                t = by[f"{measure} {s}/{mode} vs defaults/{mode}"]
                assert (
                    t["verdict"].endswith("cannot be shown at 0 pairs") if p == "same runs" else f"{t['p']:.2g}" == p
                ), (s, mode, measure)
                checked += 1
    assert checked == 30 + 30
    late = [t["label"] for t in by["_"]["explore"] if "after its settings had started" in t["registration"]]
    assert len(late) == 4 and all("before/" in label for label in late)  # 'before' reused runs older than the claims
    assert by["_"]["family_size"] == 20


def test_the_precision_study_regenerated_gives_the_committed_numbers():
    by = report_of("precision", "precision/epyc_2026-12-17")
    for t in committed("precision/epyc_2026-12-17/comparison.json"):
        new = by[f"{t['measure']} bfloat16/{t['mode']} vs float32/{t['mode']}"]
        assert new["p"] == pytest.approx(t["wilcoxon_p"]) and new["median_a"] == pytest.approx(t["bfloat16"])
        assert new["median_b"] == pytest.approx(t["float32"])
    assert by["_"]["family_size"] == 0 and not by["_"]["claims"]


@pytest.mark.slow
def test_report_only_without_a_folder_and_an_unreachable_scheduler_are_one_line(tmp_path, capsys):
    import socket

    path = study_file(tmp_path)
    assert study_main(["demo", "--config", str(path), "--out", str(tmp_path / "none"), "--report-only"]) == 2
    assert "--report-only: no study folder" in capsys.readouterr().err and not (tmp_path / "none").exists()
    with socket.socket() as s:  # a port on 127.0.0.1 that nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert (
        study_main(["demo", "--config", str(path), "--out", str(tmp_path / "out"), "--dask", f"tcp://127.0.0.1:{port}"])
        == 2
    )
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot reach the scheduler" in err[0] and not (tmp_path / "out").exists()


@pytest.mark.slow
def test_the_local_cluster_speaks_tls_and_refuses_a_client_without_its_credentials():
    """The study's LocalCluster: every address on 127.0.0.1, over TLS with temporary credentials; its own client runs a
    task, a client without the credentials cannot connect; the dashboard is on a free port of 127.0.0.1, not 8787."""
    import socket

    from distributed import Client

    from mjx_space.study.cluster import local_cluster

    cluster = local_cluster(1)
    try:
        assert cluster.scheduler_address.startswith("tls://127.0.0.1:")
        assert cluster.dashboard_link.startswith("http://127.0.0.1:") and ":8787/" not in cluster.dashboard_link
        with Client(cluster) as client:
            assert client.submit(sum, [1, 2]).result() == 3
        with pytest.raises(Exception):  # noqa: B017 - distributed raises its own types for a TLS address without TLS
            Client(cluster.scheduler_address, timeout=5)
        with socket.socket() as s:
            assert s.connect_ex(("127.0.0.1", 8787)) != 0
    finally:
        cluster.close()


def test_the_pages_slurm_recipe_asks_slurm_for_what_the_page_says():
    """docs/studies.md's SLURMCluster snippet, its arguments read from the page, as the installed dask-jobqueue writes
    its job script (no SLURM needed): 2 CPUs and 12 GB a job, 4 hours, the devices exported, one thread per worker."""
    import ast
    import textwrap

    from dask_jobqueue.slurm import SLURMJob

    page = (Path(__file__).parents[1] / "docs" / "studies.md").read_text()
    code = page.split("from dask_jobqueue import SLURMCluster", 1)[1].split("```", 1)[0]
    tree = ast.parse(textwrap.dedent(code))
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", "") == "SLURMCluster")
    kwargs = {k.arg: ast.literal_eval(k.value) for k in call.keywords}
    script = SLURMJob(scheduler="tcp://127.0.0.1:8786", name="w", **kwargs).job_script()
    for line in (
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --mem=12G",
        "#SBATCH -t 04:00:00",
        "export MJX_SPACE_CPU_DEVICES=2",
    ):
        assert line in script.splitlines(), (line, script)
    assert "--nthreads 1" in script


def test_a_setting_whose_process_died_after_its_results_is_finished_when_the_study_runs_again(tmp_path, monkeypatch):
    """results.json is written before the figures and the published runs (RUNS_H): a process killed between them (the
    OOM killer did, on a pooled h's figure) left a setting the runner skipped; it is now finished from its
    checkpoints, once."""
    from mjx_space.shape import RUNS_H
    from mjx_space.study import local

    sub = tmp_path / "setting"
    (sub / "checkpoints" / "embeddings").mkdir(parents=True)
    (sub / "results.json").write_text("{}")
    done = []
    monkeypatch.setattr(local, "load", lambda folder: ({}, {}))
    monkeypatch.setattr(local, "save_all", lambda folder, results, embedding: done.append("figures"))
    monkeypatch.setattr(local, "publish_runs", lambda folder: done.append("runs") or (folder / RUNS_H).write_bytes(b""))
    assert local.finish_published(sub) and done == ["figures", "runs"]
    assert not local.finish_published(sub) and done == ["figures", "runs"]
    assert not local.finish_published(tmp_path / "committed")  # no checkpoints: a published folder is left as it is

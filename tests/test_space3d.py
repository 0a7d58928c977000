"""The sensor in 3-D: the lift, the vertical arm and a flying base against closed forms, bodies from MJCF files,
the quasi-random grid, and the dimension estimates."""

from pathlib import Path

import jax
import numpy as np
import pytest

import mjx_space as ms
from mjx_space.body import PITCH_RANGE, SHOULDER, body_xml, check_body
from mjx_space.config import QMC_POINTS, ConfigError
from mjx_space.explore import explore, motor_grid
from mjx_space.motors import Body, MjcfBody
from mjx_space.results import dimension_count, participation_ratio
from mjx_space.sweep import main

ROOT = Path(__file__).parents[1]
RNG = np.random.default_rng(0)
M = RNG.uniform(-1, 1, (300, 4))
BASE = RNG.uniform(-1.5, 1.5, (300, 2))


def study_copy(tmp_path, base: str, name: str):
    """The committed dim_planar and BASE (docs/dimension/) copied into tmp_path, and BASE again as NAME, to doctor."""
    import shutil

    for setting in ("dim_planar", base):
        shutil.copytree(ROOT / "docs" / "dimension" / setting, tmp_path / setting)
    return Path(shutil.copytree(tmp_path / base, tmp_path / name))


def planar_xy(m, base):
    angles = np.cumsum(np.pi * np.asarray(m, np.float64)[..., :3], axis=-1)
    return np.stack([0.5 * np.cos(angles).sum(-1), 0.5 * np.sin(angles).sum(-1)], -1) + base


def vertical_xyz(m, base):
    """A yaw pi m_1 turns a 1 m horizontal link; two 0.25 m links pitch down by PITCH_RANGE m_2 and then m_3 more."""
    m = np.asarray(m, np.float64)
    yaw, a2, a3 = np.pi * m[:, 0], PITCH_RANGE * m[:, 1], PITCH_RANGE * (m[:, 1] + m[:, 2])
    r = 1.0 + 0.25 * np.cos(a2) + 0.25 * np.cos(a3)
    z = SHOULDER - 0.25 * np.sin(a2) - 0.25 * np.sin(a3)
    return np.stack([r * np.cos(yaw) + base[:, 0], r * np.sin(yaw) + base[:, 1], z], -1)


@pytest.mark.slow
def test_the_lift_slides_the_planar_arms_sensor_vertically():
    body = Body(n_distractors=0, lift=0.2)
    p = np.asarray(ms.sensor_position(M, BASE, body))
    np.testing.assert_allclose(p[:, :2], planar_xy(M, BASE), atol=2e-5)
    np.testing.assert_allclose(p[:, 2], 1.6 + 0.2 * M[:, 3], atol=2e-6)


def test_the_vertical_arm_follows_its_closed_form_and_its_distractor_moves_nothing():
    body = Body(arm="vertical")
    np.testing.assert_allclose(ms.sensor_position(M, BASE, body), vertical_xyz(M, BASE), atol=2e-5)
    other = M.copy()
    other[:, 3] = -other[:, 3]
    np.testing.assert_array_equal(ms.sensor_position(M, BASE, body), ms.sensor_position(other, BASE, body))
    with pytest.raises(ValueError, match="sensor_position"):
        ms.sensor_pose(M, BASE, body)


@pytest.mark.parametrize(
    "body, joints",
    [
        (Body(), ("theta1", "theta2", "theta3")),
        (Body(arm="vertical"), ("theta1", "theta2", "theta3")),
        (Body(n_distractors=0, lift=0.3), ("theta1", "theta2", "theta3", "lift")),
    ],
)
@pytest.mark.slow
def test_a_body_written_as_mjcf_and_read_back_gives_its_positions(tmp_path, body, joints):
    """body_xml's file as `body: {mjcf, sensor, joints}`: the same positions to float32 rounding (the file's ranges: the
    hinges unlimited (+-pi), the pitches' and the lift's as written)."""
    path = tmp_path / "agent.xml"
    path.write_text(body_xml(body))
    read = Body(n_distractors=body.n_distractors, mjcf=MjcfBody(str(path), "sensor", joints))
    want = np.asarray(ms.sensor_position(M, BASE, body))
    got = np.asarray(ms.sensor_position(M, BASE, read))
    np.testing.assert_allclose(got[:, : want.shape[1]], want, atol=3e-6)
    if want.shape[1] == 2:
        np.testing.assert_allclose(got[:, 2], 1.6, atol=1e-6)


@pytest.mark.slow
def test_dim_vertical_arcs_body_is_the_vertical_arm_with_its_yaw_short_of_a_turn():
    """The shipped MJCF of dim_vertical_arc (the package's bodies/vertical_arm.xml, read with the experiment's ranges)
    puts the sensor where the vertical arm's closed form does with the yaw 2.5 m_1 instead of pi m_1, with the same 4
    motors."""
    from mjx_space.experiments import PACKAGE_FILE, load_config

    cfg, paired = (load_config(name, path=PACKAGE_FILE).model_dump() for name in ("dim_vertical_arc", "dim_vertical"))
    assert {k: v for k, v in cfg.items() if cfg[k] != paired[k]}.keys() == {"arm", "body"}
    body = Body.of(load_config("dim_vertical_arc", path=PACKAGE_FILE))
    assert body.n_motors == Body.of(load_config("dim_vertical", path=PACKAGE_FILE)).n_motors == 4
    short = M.copy()
    short[:, 0] *= 2.5 / np.pi
    np.testing.assert_allclose(ms.sensor_position(M, BASE, body), vertical_xyz(short, BASE), atol=2e-5)


@pytest.mark.slow
def test_an_exploration_in_3d_renders_from_the_bodys_pose_and_a_flying_base_from_its_height():
    body = Body(n_distractors=0, lift=0.2)
    rooms, data = explore(jax.random.PRNGKey(3), 1, 24, body=body, hop_z=0.15)
    room = jax.tree.map(lambda x: x[0], rooms)
    assert data.p_t.shape == (3, 24, 3) and data.base_t.shape == (3, 24, 3)
    z_base = np.asarray(data.base_t[..., 2])
    assert (
        np.all(z_base[1] == 0) and np.abs(z_base[0]).max() > 0.05 and np.abs(z_base).max() <= 0.15
    )  # static on the floor
    np.testing.assert_array_equal(data.base_t[0], data.base_tp1[0])  # nominal: one hop for both
    assert np.all(data.base_t[2, :, 2] != data.base_tp1[2, :, 2])  # dynamic: another height at t+1
    for mode in range(3):
        pose = ms.SensorPose(
            data.p_t[mode, :, :2] + data.base_t[mode, :, :2], data.p_t[mode, :, 2] + data.base_t[mode, :, 2]
        )
        np.testing.assert_array_equal(np.asarray(ms.render(room, pose)).reshape(24, -1), data.s_t[mode])
    _, flat = explore(jax.random.PRNGKey(3), 1, 24, body=body)
    np.testing.assert_array_equal(flat.m_t, data.m_t)  # the heights have their own key: the motor draws stay
    np.testing.assert_array_equal(flat.base_t, data.base_t[..., :2])


def test_beyond_50000_states_the_grid_is_a_balanced_sobol_set():
    """7^6 states would be 117,649: 4096 scrambled Sobol' points instead, each coordinate's 8 equal bins holding 512
    exactly."""
    g = np.asarray(motor_grid(7, 6))
    assert g.shape == (QMC_POINTS, 6) and np.all(np.abs(g) <= 1)
    for k in range(6):
        assert np.all(np.histogram(g[:, k], bins=8, range=(-1, 1))[0] == QMC_POINTS // 8)
    np.testing.assert_array_equal(g, motor_grid(7, 6))
    assert motor_grid(7, 5).shape == (16807, 5)


@pytest.mark.slow
def test_the_dimension_estimates_follow_their_closed_forms():
    assert participation_ratio([1, 1, 1]) == pytest.approx(3) and participation_ratio([1, 0, 0]) == pytest.approx(1)
    assert participation_ratio([1, 1, 0.5]) == pytest.approx(2.25**2 / 2.0625)
    assert dimension_count([1, 0.5, 0.05]) == 2 and dimension_count([2, 0.3, 0.21]) == 3
    for body, want in ((Body(), 2), (Body(n_distractors=0, lift=0.2), 3), (Body(arm="vertical"), 3)):
        p = np.asarray(ms.sensor_position(motor_grid(7, 4), np.zeros(2), body))
        assert dimension_count(np.linalg.svd(p - p.mean(0), compute_uv=False)) == want


@pytest.mark.slow
def test_a_workspace_that_leaves_the_room_is_refused_with_its_share(tmp_path):
    path = tmp_path / "agent.xml"
    path.write_text(body_xml(Body(n_distractors=0, lift=0.3)))
    high = Body(n_distractors=0, mjcf=MjcfBody(str(path), "sensor", ("theta1", "theta2", "theta3", "lift"), height=0.2))
    with pytest.raises(ConfigError, match=r"body: 25\.0% of the evaluation grid"):
        check_body(high, motor_grid(4, 4), 1.5)
    check_body(Body(n_distractors=0, lift=0.3), motor_grid(4, 4), 1.5)
    with pytest.raises(ConfigError, match="leave the room"):
        check_body(Body(n_distractors=0, lift=0.3), motor_grid(4, 4), 1.5, hop_z=0.2)


BAD = (
    '<mujoco><worldbody><body name="b" pos="0 0 1.5"><joint name="ball" type="ball"/><joint name="slide" type="slide"/>'
    '<geom size="0.1"/><site name="s"/></body></worldbody></mujoco>'
)


@pytest.mark.parametrize(
    "body, needle",
    [
        ("{mjcf: missing.xml, sensor: s, joints: [j]}", "missing.xml: no such file"),
        ("{mjcf: bad.xml, sensor: nowhere, joints: [slide]}", "sensor 'nowhere' is neither a site nor a body"),
        ("{mjcf: bad.xml, sensor: s, joints: [elbow]}", "joint 'elbow' is not in"),
        ("{mjcf: bad.xml, sensor: s, joints: [ball]}", "joint 'ball' is a ball joint"),
        ("{mjcf: bad.xml, sensor: s, joints: [slide]}", "slide joint 'slide' has no range"),
        ("{mjcf: broken.xml, sensor: s, joints: [slide]}", "MuJoCo cannot read it"),
        (
            "{mjcf: bad.xml, sensor: s, joints: [slide], ranges: [[-0.1, 0.1]], height: 1.0}",
            "100.0% of the evaluation grid",
        ),
        ("{mjcf: bad.xml, sensor: nowhere, joints: [slide]}", "(sites: s; bodies: b)"),
        ("{mjcf: broken.xml, sensor: s, joints: [slide]}", "Line number=1"),
        (
            "{mjcf: bad.xml, sensor: s, joints: [slide, slide], ranges: [[-0.1, 0.1], [-0.1, 0.1]]}",
            "joint 'slide' is listed twice",
        ),
        (
            "{mjcf: massless.xml, sensor: s, joints: [yaw]}",
            (
                "MuJoCo cannot compile it (Error: mass and inertia of moving bodies must be larger than mjMINVAL;"
                " Element name 'arm', id 1, line 1)"
            ),
        ),
        ("{mjcf: mesh.xml, sensor: s, joints: [yaw]}", "MuJoCo cannot"),
    ],
)
def test_bad_mjcf_bodies_one_line_exit_2_nothing_written(tmp_path, capsys, monkeypatch, body, needle):
    code, err = _sweep_with_body(tmp_path, capsys, monkeypatch, body)
    assert code == 2 and len(err.splitlines()) == 1 and needle in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_joint_that_never_moves_the_sensor_is_a_named_warning_and_the_body_passes_its_check(
    tmp_path, capsys, monkeypatch
):
    code, err = _sweep_with_body(
        tmp_path, capsys, monkeypatch, "{mjcf: still.xml, sensor: s, joints: [yaw, tip]}", "--check"
    )
    assert code == 0 and not (tmp_path / "out").exists(), err
    warned = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warned) == 1 and "joint 'tip' does not move the sensor 's'" in warned[0] and "yaw" not in warned[0], err


def _sweep_with_body(tmp_path, capsys, monkeypatch, body: str, *flags: str) -> tuple[int, str]:
    """The tiny sweep of one MJCF body (files of bad bodies written beside it): its exit code and its stderr."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.xml").write_text(BAD)
    (tmp_path / "broken.xml").write_text("<mujoco><worldbody><body>")
    arm = (
        '<body name="arm" pos="0 0 1.5"><joint name="yaw" axis="0 0 1"/>{geom}<site name="s" pos="0.5 0'
        ' 0"/>{tip}</body>'
    )
    tip = '<body name="tip" pos="0.5 0 0"><joint name="tip" axis="0 0 1"/><geom size="0.05"/></body>'
    for name, geom, extra, child in (
        ("massless", "", "", ""),
        ("mesh", '<geom type="mesh" mesh="m"/>', '<asset><mesh name="m" file="nothere.stl"/></asset>', ""),
        ("still", '<geom size="0.1"/>', "", tip),
    ):
        (tmp_path / f"{name}.xml").write_text(
            f"<mujoco>{extra}<worldbody>{arm.format(geom=geom, tip=child)}</worldbody></mujoco>"
        )
    (tmp_path / "e.yaml").write_text(
        "experiments:\n  tiny:\n    n_runs: 1\n    n_rooms: 1\n    n_transitions: 64\n    n_epochs: 1\n"
        f"    batch_size: 32\n    grid_n: 3\n    body: {body}\n"
    )
    code = main(["--experiment", "tiny", "--config", "e.yaml", "--out", "out", "--no-progress", *flags])
    return code, capsys.readouterr().err.strip()


def test_twonn_finds_the_dimension_of_uniform_points_and_none_on_a_lattice():
    """intrinsic.estimate's TwoNN (the check behind docs/dimension.md's TwoNN paragraph): d of uniform points in a flat
    subspace, over 5 seeds (bounds: the 5 seeds' spread, 0.99-1.05, 1.87-2.04, 2.88-3.08, widened by half a tenth of
    d); on a lattice, whose nearest neighbours tie, no dimension (0): the reason it runs on the motor sample."""
    from mjx_space.intrinsic import estimate

    rng = np.random.default_rng(0)
    for d, (lo, hi) in ((1, (0.95, 1.2)), (2, (1.8, 2.1)), (3, (2.7, 3.15))):
        est = [estimate(np.c_[rng.uniform(size=(4000, d)), np.zeros((4000, 2))])["twonn"] for _ in range(5)]
        assert all(lo < e < hi for e in est), (d, est)
    lattice = np.stack(np.meshgrid(np.arange(10.0), np.arange(10.0)), -1).reshape(-1, 2)  # local PCA needs 51 points
    assert estimate(lattice)["twonn"] == 0.0


def test_hs_directions_past_the_second_are_told_apart_as_space_bend_or_neither():
    """shape.directions() and shape.split(): on closed-form h, a bowl over the plane is a bend (affine R^2 0, cubic 1,
    sv ratio sqrt(0.25 var(x^2 + y^2) / var(x))), a scaled height a direction of space, independent noise neither (its
    bounds: 10x and 2x the largest of 50 seeds, 0.0021 and 0.028).
    """
    from mjx_space import shape as dimension

    rng = np.random.default_rng(1)
    rotate = np.linalg.qr(rng.normal(size=(5, 5)))[0]
    axis = np.linspace(-1, 1, 21)
    xy = np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2)
    var_x, var_sq = np.var(axis), 2 * np.var(axis**2)
    bowl = dimension.directions(np.c_[xy, 0.5 * (xy**2).sum(1), np.zeros((len(xy), 2))] @ rotate, xy)
    assert bowl[2]["sv_over_first"] == pytest.approx(np.sqrt(0.25 * var_sq / var_x), rel=1e-6)
    assert bowl[2]["r2_affine"] < 1e-9 and bowl[2]["r2_cubic"] > 1 - 1e-9
    xyz = np.stack(np.meshgrid(axis[::2], axis[::2], axis[::2]), -1).reshape(-1, 3)
    height = dimension.directions(np.c_[xyz[:, :2], 0.2 * xyz[:, 2], np.zeros((len(xyz), 2))] @ rotate, xyz)
    assert height[2]["sv_over_first"] == pytest.approx(0.2, rel=1e-6)
    assert height[2]["r2_affine"] > 1 - 1e-9 and height[2]["r2_cubic_xy"] < 1e-9
    noise = dimension.directions(np.c_[xy, 0.3 * rng.normal(size=len(xy)), np.zeros((len(xy), 2))] @ rotate, xy)
    assert noise[2]["r2_affine"] < 0.02 and noise[2]["r2_cubic"] < 0.06
    bowl_split = dimension.split(np.c_[xy, 0.5 * (xy**2).sum(1), np.zeros((len(xy), 2))] @ rotate, xy)
    assert (bowl_split["dim_h_affine"], bowl_split["dim_h_rest"]) == (2, 1)
    assert bowl_split["r2_h_affine"] == pytest.approx(2 * var_x / (2 * var_x + 0.25 * var_sq), rel=1e-6)
    assert bowl_split["r2_h_poly"] > 1 - 1e-9
    assert bowl_split["sv_rest"][0] == pytest.approx(bowl[2]["sv_over_first"], rel=1e-6)
    height_split = dimension.split(np.c_[xyz[:, :2], 0.2 * xyz[:, 2], np.zeros((len(xyz), 2))] @ rotate, xyz)
    assert (height_split["dim_h_affine"], height_split["dim_h_rest"]) == (3, 0)
    assert height_split["r2_h_affine"] > 1 - 1e-9
    assert height_split["sv_affine"][2] == pytest.approx(0.2, rel=1e-6)


def test_the_first_motors_circle_is_measured_closed_open_or_absent():
    """shape.wrap(): h = p closes the circle (gap 0, D0 0); h the first motor's value unrolled opens it, gap 2 over the
    median pair distance 2/3 of 7 x 2 states (pairs at 0..6 steps of 1/3: 7, 24, 20, 16, 12, 8, 4); a body whose ends do
    not meet has no circle."""
    from mjx_space import shape as dimension

    m = np.stack(np.meshgrid(np.linspace(-1, 1, 7), [-1.0, 1.0], indexing="ij"), -1).reshape(-1, 2)
    ring = np.c_[np.cos(np.pi * m[:, 0]), np.sin(np.pi * m[:, 0])]
    closed = dimension.wrap(ring, ring, m)
    assert closed["wrap_gap"] < 1e-9 and closed["D0_away"] < 1e-6 and closed["D10_away"] < 1e-6
    assert closed["r2_affine_away"] > 1 - 1e-9
    assert dimension.wrap(np.c_[m[:, 0], np.zeros(len(m))], ring, m)["wrap_gap"] == pytest.approx(3.0, rel=1e-9)
    assert dimension.wrap(m, m, m) == {}


@pytest.mark.slow
def test_the_circles_gap_on_a_grid_seen_in_ten_rooms_is_the_one_rooms():
    """A grid larger than WRAP_POINTS (the sensory control's pooled h: 10 rooms x 2,401 states) spreads its median
    distance over a fixed draw: ten identical copies of the committed predictor's h give each run's own wrap_gap to 1%
    (0.1% to 0.2% on runs 0-2); the committed grids have fewer points, so their numbers stay as they were."""
    from mjx_space import shape

    runs = shape.embeddings(Path(__file__).parent.parent / "docs" / "controls" / "predict")
    for run in (0, 1, 2):
        h, p, m = (np.asarray(runs[run][k], np.float64) for k in ("nominal", "p", "m"))
        assert len(h) <= shape.WRAP_POINTS
        one = shape.wrap(h, p, m)["wrap_gap"]
        ten = shape.wrap(np.tile(h, (10, 1)), np.tile(p, (10, 1)), np.tile(m, (10, 1)))["wrap_gap"]
        assert ten == pytest.approx(one, rel=0.01), run


def dimension_report(folder: Path) -> dict:
    """The dimension study's report of a folder holding some of its settings: its tests by label."""
    from mjx_space.study import spec
    from mjx_space.study.analysis import analyse

    res = analyse(spec.get_study("dimension"), folder).report
    return {t["label"]: t for t in res["claims"] + res["explore"]} | {"_": res}


@pytest.mark.slow
def test_an_arc_setting_is_paired_with_its_full_turn_one(tmp_path):
    """The dimension study pairs dim_vertical_arc with dim_vertical run by run: here the committed dim_vertical with
    every D halved and every affine R^2 raised by 0.01 stands for the arc, so each D is half the full turn's in 10 of 10
    runs."""
    import json

    arc = study_copy(tmp_path, "dim_vertical", "dim_vertical_arc")
    res = json.loads((arc / "results.json").read_text())
    for r in res["runs"]:
        r["D0"], r["D10"] = r["D0"] / 2, r["D10"] / 2
    (arc / "results.json").write_text(json.dumps(res))
    found = json.loads((arc / "directions.json").read_text())
    for modes in found.values():
        for d in modes.values():
            d["r2_h_affine"] += 0.01
    (arc / "directions.json").write_text(json.dumps(found))
    by = dimension_report(tmp_path)
    for mode in ("nominal", "static", "dynamic"):
        for measure in ("D0", "D10"):
            t = by[f"{measure} dim_vertical_arc/{mode} < dim_vertical/{mode}"]
            assert t["ratio"] == pytest.approx(0.5) and t["n_way"] == 10 and t["p"] == pytest.approx(2.0**-10)
        t = by[f"r2_h_affine dim_vertical_arc/{mode} > dim_vertical/{mode}"]
        assert t["n_way"] == 10 and t["p"] == pytest.approx(2.0**-10)
    assert by["D0 dim_vertical_arc/nominal < dim_vertical/nominal"]["registration"].startswith(
        "exploratory: no registration"
    )


def test_a_flying_setting_is_paired_with_the_lifts(tmp_path):
    """The dimension study pairs dim_flying with dim_lift run by run: the committed dim_lift with nominal's third
    singular value doubled and its D halved stands for the flying base, so each goes the flying base's way in 10 of 10
    runs; static (the same runs in both) ties in every run and is not tested."""
    import json

    fly = study_copy(tmp_path, "dim_lift", "dim_flying")
    res = json.loads((fly / "results.json").read_text())
    for r in res["runs"]:
        if r["mode"] == "nominal":
            r["sv_h"][2] *= 2
            r["D0"], r["D10"] = r["D0"] / 2, r["D10"] / 2
    (fly / "results.json").write_text(json.dumps(res))
    by = dimension_report(tmp_path)
    t = by["sv3_sv2 dim_flying/nominal > dim_lift/nominal"]
    assert t["ratio"] == pytest.approx(2.0) and t["n_way"] == 10 and t["p"] == pytest.approx(2.0**-10)
    for measure in ("D0", "D10"):
        t = by[f"{measure} dim_flying/nominal < dim_lift/nominal"]
        assert t["ratio"] == pytest.approx(0.5) and t["n_way"] == 10 and t["p"] == pytest.approx(2.0**-10)
        assert (
            by[f"{measure} dim_flying/static < dim_lift/static"]["verdict"] == "exploratory; cannot be shown at 0 pairs"
        )


def test_an_h_of_five_dimensions_is_drawn_on_its_first_three_principal_axes():
    """plots.embedding_figure: a 5-D h whose variance lies in coordinates 3-5 shows those, not its first three
    coordinates."""
    import matplotlib

    matplotlib.use("Agg")
    from mjx_space import plots

    axis = np.linspace(-1, 1, 5)
    p = np.stack(np.meshgrid(axis, axis, axis), -1).reshape(-1, 3)
    h = np.c_[np.zeros((len(p), 2)), 3 * p[:, 0], 2 * p[:, 1], p[:, 2]]
    results = {
        "experiment": "t",
        "config": {"modes": ["nominal"]},
        "runs": [{"run": 0, "mode": "nominal", "D0": 0.1, "D10": 0.01, "sv_h": [3.0, 2.0, 1.0, 0.01, 0.01]}],
    }
    fig = plots.embedding_figure(results, {"p": p, "nominal": h, "q_nominal": h, "run_nominal": np.asarray(0)})
    drawn = np.stack(fig.axes[0].collections[1]._offsets3d, -1)
    centred = h - h.mean(0)
    for k, column in enumerate((2, 3, 4)):
        assert abs(np.corrcoef(drawn[:, k], centred[:, column])[0, 1]) > 1 - 1e-9
    assert fig.axes[0].get_xlabel() == "h's axis 1"


def test_the_3d_figure_draws_the_rings_over_the_dots():
    """plots.embedding_figure in 3-D: matplotlib's depth sort would bury the rings A p + b under a pooled h's thousands
    of dots; they are drawn last, from any side."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from mjx_space import plots

    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (50, 2))
    h = rng.normal(size=(500, 3))
    results = {
        "experiment": "t",
        "config": {"modes": ["nominal"]},
        "runs": [{"run": 0, "mode": "nominal", "D0": 0.2, "D10": 0.05}],
    }
    embedding = {"p": np.tile(p, (10, 1)), "m": np.tile(p, (10, 1)), "nominal": h, "q_nominal": h[:50] * 0.1}
    fig = plots.embedding_figure(results, embedding | {"run_nominal": np.asarray(0)})
    ax = fig.axes[0]
    rings, dots = ax.collections
    assert not ax.computed_zorder and rings.get_zorder() > dots.get_zorder()
    drawn = []
    for artist in (rings, dots):
        artist.draw = (lambda a, old: lambda renderer: (drawn.append(a), old(renderer))[1])(artist, artist.draw)
    FigureCanvasAgg(fig).draw()
    assert drawn == [dots, rings]

"""`python -m mjx_space.world`: the pictures and the MJCF room it writes."""

import matplotlib
import mujoco
import numpy as np
import pytest
from matplotlib.image import imread

from mjx_space.world import main


@pytest.mark.slow
def test_world_writes_pictures_and_a_room_mujoco_loads(tmp_path):
    backend = matplotlib.get_backend()
    assert main(["--out", str(tmp_path), "--seed", "1"]) == 0
    overview = imread(tmp_path / "overview.png")
    assert overview.shape[:2] == (256, 256) and np.ptp(overview[..., :3]) > 0.2
    assert imread(tmp_path / "sensations.png").shape[0] > 100
    model = mujoco.MjModel.from_xml_string((tmp_path / "room.xml").read_text())
    assert model.ngeom > 16
    assert matplotlib.get_backend() == backend
    assert not list(tmp_path.glob(".*tmp*"))


@pytest.mark.slow
def test_world_pictures_of_the_ether_and_a_turning_camera(tmp_path):
    assert main(["--out", str(tmp_path), "--world", "ether", "--camera-yaw", "motor", "--n-joints", "2"]) == 0
    ether = imread(tmp_path / "overview.png")
    assert ether.shape[:2] == (160, 160) and np.ptp(ether[..., :3]) > 0.2
    near = np.abs(np.diff(ether[..., :3], axis=0)).mean()
    assert near < 0.2 * np.abs(ether[:80, :, :3] - ether[80:, :, :3]).mean()  # smooth: neighbours alike, far points not
    assert imread(tmp_path / "sensations.png").shape[0] > 100 and not (tmp_path / "room.xml").exists()


def test_the_agent_figures_arm_is_the_closed_form_planar_arm():
    """world.arm_points (MuJoCo's kinematics of the agent's model): base, joints every 0.5 m at the summed angles pi *
    m, ending at the sensor."""
    from mjx_space.body import Body
    from mjx_space.world import arm_points

    m, base = np.array([0.35, -0.45, 0.6, 0.0]), np.array([-0.8, -0.6])
    pts = arm_points(m, base, Body())
    angles = np.cumsum(np.pi * m[:3])
    joints = base + np.cumsum(np.c_[0.5 * np.cos(angles), 0.5 * np.sin(angles)], 0)
    np.testing.assert_allclose(pts[-1, :2], joints[-1], atol=1e-5)
    for j in joints:
        assert np.min(np.linalg.norm(pts[:, :2] - j, axis=1)) < 1e-5
    assert pts[-1, 2] == pytest.approx(1.6)

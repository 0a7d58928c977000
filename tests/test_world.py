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

"""The image statistics: the measures on a closed-form world, and the reference look within the reference's ranges."""

import json
import subprocess
import sys

import numpy as np
import pytest

import mjx_space as ms
from mjx_space.imagestats import MEASURES, MOVES, REFERENCE, room_statistics

# Our medians over 10 rooms stay within these factors of the reference's medians (seeds 0-4 measured:
# docs/reference.md, "Image statistics"); lum_mean, signed, within LUM_MEAN_BAND of it.
FACTOR = 1.5
LUM_MEAN_BAND = 0.15


def test_measures_of_a_closed_form_world():
    """Images whose every value is a x (eye's x) + c: var = a^2 var(x), dx_D = (a D)^2, dy_D = 0, no contrast inside an
    image."""
    rng = np.random.default_rng(0)
    eyes = rng.uniform(-2.4, 2.4, (500, 2))
    a = 40.0  # uint8 units per metre
    value = lambda xy: np.broadcast_to(np.round(128 + a * xy[..., 0])[..., None, None, None], xy.shape[:-1] + (4, 4, 3))
    moved = np.stack(
        [np.stack([value(np.minimum(eyes + d * np.eye(2)[axis], 2.45)) for d in MOVES]) for axis in range(2)]
    )
    got = room_statistics(value(eyes).astype(np.uint8), moved.astype(np.uint8), eyes)
    s = np.round(128 + a * eyes[:, 0]) / 127.5 - 1
    assert got["var"] == pytest.approx(np.var(s), rel=1e-5)
    assert got["pix_std_img"] == pytest.approx(0.0, abs=1e-6)
    assert got["lum_std_within_room"] == pytest.approx(np.std(s), rel=1e-5)
    for d in MOVES:
        assert got[f"dx{d}"] == pytest.approx((a * d / 127.5) ** 2, rel=0.05)  # uint8 rounding
        assert got[f"dy{d}"] == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_reference_look_is_within_the_reference_statistics(seed):
    stats = ms.image_statistics(ms.Style(), seed=seed)["summary"]
    for m in MEASURES:
        ours, ref = stats[m][0], REFERENCE[m][0]
        if m == "lum_mean":
            assert abs(ours - ref) < LUM_MEAN_BAND, (m, ours, ref)
        else:
            assert ref / FACTOR < ours < ref * FACTOR, (m, ours, ref)


@pytest.mark.slow
def test_the_plain_look_is_not():
    """The earlier look: twice the reference's contrast inside an image and swing of brightness with position."""
    stats = ms.image_statistics(ms.Style(look="plain", texture_detail=0.0, shading="phong"), seed=0)["summary"]
    assert stats["pix_std_img"][0] > FACTOR * REFERENCE["pix_std_img"][0]
    assert stats["lum_std_within_room"][0] > FACTOR * REFERENCE["lum_std_within_room"][0]


@pytest.mark.slow
def test_stats_command_writes_every_measure(tmp_path):
    cmd = [
        sys.executable,
        "-m",
        "mjx_space.world",
        "--stats",
        "--rooms",
        "2",
        "--positions",
        "20",
        "--out",
        str(tmp_path),
        "--look",
        "checker",
    ]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    stats = json.loads((tmp_path / "image_stats.json").read_text())
    assert stats["style"]["look"] == "checker" and len(stats["rooms"]) == 2
    assert set(stats["summary"]) == set(MEASURES) and "reference simulator" in done.stdout
    bad = subprocess.run(cmd[:-2] + ["--texture-detail", "-1"], capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and "--texture-detail" in bad.stderr

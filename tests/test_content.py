"""What the content studies need: `room_seed` gives new rooms with the same motor draws, hops, shuffles and initial
weights, so that two worlds pair run by run."""

import jax
import numpy as np
import pytest

from mjx_space.experiments import load_config
from mjx_space.run import run_key
from mjx_space.train import make_train


@pytest.mark.slow
def test_room_seed_changes_the_rooms_and_nothing_else():
    key = run_key(0, 1)
    runs = {}
    for seed in (0, 1, 2):
        t = make_train(load_config("smoke", overrides={"room_seed": seed, "precision": "float32"}))
        runs[seed] = (t.data(key), t.start(key), t.parts.batches(jax.tree.map(lambda x: x[0], t.start(key))))
    (d0, s0, b0), (d1, s1, b1), (d2, _, _) = runs[0], runs[1], runs[2]
    for name in ("m_t", "m_tp1", "p_t", "base_t"):
        if hasattr(d0, name):
            np.testing.assert_array_equal(getattr(d0, name), getattr(d1, name), err_msg=name)
    jax.tree.map(np.testing.assert_array_equal, s0.params, s1.params)  # the same initial weights, bit for bit
    np.testing.assert_array_equal(b0, b1)  # the same shuffles
    assert np.mean(d0.s_t != d1.s_t) > 0.5 and np.mean(d1.s_t != d2.s_t) > 0.5  # other pictures: other rooms


def test_the_probe_decodes_an_affine_image_of_p_and_not_noise():
    from mjx_space.shape import probe

    rng = np.random.default_rng(0)
    p = rng.uniform(-1, 1, (2401, 2))
    assert probe(p @ rng.normal(size=(2, 3)) + 0.5, p) > 0.999
    assert probe(rng.normal(size=(2401, 3)), p) < 0.01


def test_two_runs_h_apart_zero_for_an_affine_copy_and_procrustes_as_scipy():
    from scipy.spatial import procrustes

    from mjx_space.shape import between

    rng = np.random.default_rng(1)
    h = rng.normal(size=(400, 3)).astype(np.float32)
    copy = h @ np.linalg.qr(rng.normal(size=(3, 3)))[0] * 2.5 + 1.0
    same = between(h, copy)
    assert same["hdist_D0"] < 1e-4 and same["hdist_D10"] < 1e-4 and same["procrustes"] < 1e-8
    noise = rng.normal(size=(400, 3))
    other = between(h, noise)
    assert other["hdist_D0"] > 0.05 and other["procrustes"] == pytest.approx(procrustes(h, noise)[2])


def unrelated_spread(x: np.ndarray) -> float:
    """The median |log(x_i / x_j)| over the ordered pairs of unrelated runs i != j."""
    ratios = np.abs(np.log(x[:, None] / x[None]))
    return float(np.median(ratios[~np.eye(len(x), dtype=bool)]))


def test_the_registered_bounds_and_margins_recompute_from_the_committed_studies():
    """content_confirm's equivalence bounds and lifetime_continued's margins, from the files they name (to 4 digits)."""
    import json
    from pathlib import Path

    from mjx_space.study.spec import get_study

    docs = Path(__file__).parent.parent / "docs"

    def nominal(path: str, key: str) -> np.ndarray:
        runs = json.loads((docs / path / "results.json").read_text())["runs"]
        return np.array([r[key] for r in sorted(runs, key=lambda r: r["run"]) if r["mode"] == "nominal"])

    pairs = json.loads((docs / "content_same_h/new_rooms/pairs.json").read_text())["reference"]
    floor = np.array([pairs[k]["nominal"]["procrustes"] for k in sorted(pairs, key=int)])
    wanted = {
        "D0": unrelated_spread(nominal("content_same_h/reference", "D0")),
        "procrustes@reference": unrelated_spread(floor),
    }
    for c in get_study("content_confirm").claims:
        r = np.exp(wanted[c.measure])
        assert c.bounds == pytest.approx((1 / r, r), abs=1e-4), c.label
    for c in get_study("lifetime_continued").claims:
        q = unrelated_spread(nominal("content_lifetime/same_rooms", c.measure))
        assert c.margin == pytest.approx(np.exp(q), abs=1e-4), c.label
        assert f"{q:.4f}" in c.why


def test_the_floor_is_as_far_as_an_unrelated_run_in_study_a():
    """The null beside study A's floor: two unrelated runs of the reference world are as far apart as the floor."""
    import json
    from pathlib import Path

    from mjx_space.shape import between, embeddings

    docs = Path(__file__).parent.parent / "docs" / "content_same_h"
    ref = embeddings(docs / "reference")
    runs = sorted(ref)
    null = [
        between(ref[i]["nominal"].astype(np.float64), ref[j]["nominal"].astype(np.float64))
        for i, j in zip(runs, runs[1:] + runs[:1])
    ]
    floor = json.loads((docs / "new_rooms" / "pairs.json").read_text())["reference"]
    assert np.median([x["hdist_D0"] for x in null]) == pytest.approx(0.0070, abs=5e-5)
    assert np.median([x["procrustes"] for x in null]) == pytest.approx(0.0044, abs=5e-5)
    assert np.median([floor[r]["nominal"]["hdist_D0"] for r in floor]) == pytest.approx(0.0071, abs=5e-5)
    assert np.median([floor[r]["nominal"]["procrustes"] for r in floor]) == pytest.approx(0.0039, abs=5e-5)


def test_the_confirmations_procrustes_excess_is_the_third_axis_or_the_stretch():
    """docs/content.md's table of content_confirm's Procrustes disparity to the reference's h (medians over the 20
    runs): of all of h, of h on its two leading principal axes, and of those two axes whitened, by scipy from the
    committed runs' h; the page's rows are these numbers."""
    from pathlib import Path

    from scipy.spatial import procrustes

    root = Path(__file__).parent.parent / "docs"
    page = (root / "content.md").read_text()
    ref = np.load(root / "content_confirm" / "reference" / "runs_h.npz")

    def plane(h: np.ndarray, white: bool) -> np.ndarray:
        u, s, _ = np.linalg.svd(h - h.mean(0), full_matrices=False)
        return u[:, :2] if white else u[:, :2] * s[:2]

    for world in ("new_rooms", "plain", "ether", "checker"):
        runs = np.load(root / "content_confirm" / world / "runs_h.npz")
        pairs = [
            (runs[f"run_{r}_nominal"].astype(np.float64), ref[f"run_{r}_nominal"].astype(np.float64)) for r in range(20)
        ]
        cells = np.median(
            [
                [
                    procrustes(a, b)[2],
                    procrustes(plane(a, False), plane(b, False))[2],
                    procrustes(plane(a, True), plane(b, True))[2],
                ]
                for a, b in pairs
            ],
            axis=0,
        )
        assert f"| `{world}` | " + " | ".join(f"{v:.4f}" for v in cells) + " |" in page, (world, cells)

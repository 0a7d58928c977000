"""Figures from a sweep's files: the paper's Figure 2a and 2b, the D(alpha) profiles, spectra.

Every figure is a function of results.json and one embedding file (h, the grid's positions p and
the projected positions A p + b per mode): each mode's median run by D0 where the sweep kept it,
else run 0. `python -m mjx_space.plots FOLDER` redraws them without JAX.
"""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.distance import cdist

from mjx_space.files import atomic_write
from mjx_space.results import FLAT, is_flat, load

COLOURS = {"nominal": "#1b9e77", "static": "#7570b3", "dynamic": "#d95f02"}


def save(fig, path: Path) -> Path:
    """Write a figure as a PNG (150 dpi, tight), atomically, and close it: every figure of the package goes out so."""
    buf = io.BytesIO()
    fig.savefig(buf, dpi=150, bbox_inches="tight")
    plt.close(fig)
    return atomic_write(path, buf.getvalue())


def _modes(results: dict, embedding: dict) -> list[str]:
    """The modes whose h, and projected positions, the embedding file holds."""
    return [m for m in results["config"]["modes"] if m in embedding and f"q_{m}" in embedding]


def _drawn(results: dict, embedding: dict, mode: str) -> dict:
    """What the figure draws for mode: its run (run_MODE, else 0), D0 and D10, and h's centred singular values.

    D0 and D10 are the recorded run's, or, for runs retrained to draw them (`python -m mjx_space.retrain`),
    the retrained run's; the singular values are those of the h drawn.
    """
    run = int(embedding.get(f"run_{mode}", 0))
    rec = dict(next(r for r in results["runs"] if r["run"] == run and r["mode"] == mode))
    retrained = results.get("median_runs_retrained", {}).get("runs", {}).get(str(run), {}).get(mode)
    if retrained is not None and f"run_{mode}" in embedding:
        rec |= {k: v["retrained"] for k, v in retrained.items()} | {"retrained": True}
    h = np.asarray(embedding[mode], float)
    rec["sv_h"] = list(np.linalg.svd(h - h.mean(0), compute_uv=False))
    return rec


def _whose(results: dict, embedding: dict) -> str:
    """Who is drawn, for a figure's title: "Run 0's" or "Each mode's median run (by D0, of 30)"."""
    modes = _modes(results, embedding)
    if not all(f"run_{m}" in embedding for m in modes):
        return "Run 0's"
    n = sum(r["mode"] == modes[0] for r in results["runs"])
    return f"Each mode's median run (by D0, of {n}):"


FLAT_NOTE = f"flat: h's third centred singular value under {FLAT:g} x its second"


def _panel_title(rec: dict, with_flat: bool = True) -> str:
    """'nominal, run 14' over 'D0 0.007, D10 0.0013' and, with h's singular values, whether h is flat (sv3 / sv2 under
    FLAT)."""
    title = (
        f"{rec['mode']}, run {rec['run']}{' (retrained)' if rec.get('retrained') else ''}\nD0 {rec['D0']:.3f}, D10"
        f" {rec['D10']:.4f}"
    )
    sv = rec.get("sv_h")
    if with_flat and sv is not None and len(sv) >= 3:
        title += f"\n{'flat' if is_flat(sv) else 'not flat'}: sv3 / sv2 = {sv[2] / sv[1]:.3f}"
    return title


def _by_mode(results: dict, key: str) -> dict[str, np.ndarray]:
    """Each mode's values of key over its runs (modes whose runs lack it left out: a network without weights on h)."""
    values = {m: [r[key] for r in results["runs"] if r["mode"] == m and key in r] for m in results["config"]["modes"]}
    return {m: np.array(v, float) for m, v in values.items() if v}


def dissimilarity_figure(results: dict):
    """Figure 2a: D0 and D10 per exploration mode over runs (violins with the runs as dots)."""
    fig, axes = plt.subplots(1, 2, figsize=(7, 3.2))
    for ax, key in zip(axes, ("D0", "D10")):
        vals = _by_mode(results, key)
        modes = list(vals)
        parts = ax.violinplot([vals[m] for m in modes], showmedians=True, showextrema=False)
        for body, m in zip(parts["bodies"], modes):
            body.set_facecolor(COLOURS.get(m, "grey"))
            body.set_alpha(0.5)
        rng = np.random.default_rng(0)
        for i, m in enumerate(modes):
            ax.scatter(
                i + 1 + rng.uniform(-0.06, 0.06, vals[m].size), vals[m], s=6, color=COLOURS.get(m, "k"), zorder=3
            )
        ax.set_xticks(range(1, len(modes) + 1), modes)
        ax.set_title(f"$D_{{{key[1:]}}}$ ({'metric' if key == 'D0' else 'topological'})", fontsize=9)
        ax.set_ylabel(f"{key} (lower: h closer to p)", fontsize=8)
        ax.set_ylim(bottom=0)
    n = len(_by_mode(results, "D0")[results["config"]["modes"][0]])
    fig.suptitle(f"Dissimilarity of h and p over {n} runs ({results['experiment']})", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return fig


def embedding_figure(results: dict, embedding: dict):
    """Figure 2b: the drawn run's h on the motor grid (dots, coloured by the sensor's x, or its height where it moves in
    3-D) over the projected positions A p + b (rings); an h of more than 3 dimensions on its first three principal axes.
    """
    p = embedding["p"]
    colour, colour_label = (p[:, 2], "sensor's height z (m)") if p.shape[1] == 3 else (p[:, 0], "sensor's x (m)")
    modes = _modes(results, embedding)
    fig = plt.figure(figsize=(3.9 * len(modes), 3.9), layout="constrained")
    dots = None
    for k, mode in enumerate(modes):
        h = np.asarray(embedding[mode])
        q = np.asarray(embedding[f"q_{mode}"])
        cols = 3 if h.shape[1] >= 3 else 2
        names = [f"h{i + 1}" for i in range(cols)]
        if h.shape[1] > 3:
            centre, main = principal_axes(h, 3)
            h, q = (h - centre) @ main.T, (q - centre) @ main.T
            names = [f"h's axis {i + 1}" for i in range(cols)]
        ax = fig.add_subplot(1, len(modes), k + 1, projection="3d" if cols == 3 else None)
        if cols == 3:
            ax.computed_zorder = False  # the rings stay over a pooled h's thousands of dots, seen from any side
        ax.scatter(
            *[q[:, i] for i in range(cols)],
            s=45,
            facecolors="none",
            edgecolors="0.35",
            linewidths=0.7,
            label="A p + b",
            zorder=2,
        )
        dots = ax.scatter(
            *[h[:, i] for i in range(cols)], s=3, c=np.asarray(colour), cmap="viridis", label="h", zorder=1
        )
        ax.set_title(_panel_title(_drawn(results, embedding, mode)), fontsize=9)
        ax.set_xlabel(names[0], fontsize=8, labelpad=-4)
        ax.set_ylabel(names[1], fontsize=8, labelpad=-4)
        if cols == 3:
            ax.set_zlabel(names[2], fontsize=8, labelpad=0)
            ax.set_box_aspect(None, zoom=0.85)
        ax.tick_params(labelsize=6, pad=0)
        if k == 0:
            ax.legend(loc="upper left", fontsize=8)
    fig.colorbar(dots, ax=fig.axes, shrink=0.6, label=colour_label)
    m = np.asarray(embedding["m"] if "m" in embedding else p)
    seen = len(np.unique(m, axis=0))
    where = f"{seen:,}-state grid" + (f" seen in {len(m) // seen} rooms (pooled)" if len(m) > seen else "")
    fig.suptitle(
        f"{_whose(results, embedding)} h on the {where} over the projected positions\n{FLAT_NOTE}",
        fontsize=10,
    )
    return fig


def principal_axes(h: np.ndarray, k: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """The centre of h and its k main axes (rows), from the SVD of the centred points."""
    centre = h.mean(0)
    _, _, vt = np.linalg.svd(h - centre, full_matrices=False)
    return centre, vt[:k]


def diameter(x: np.ndarray, rows: int = 1024) -> float:
    """The largest distance between two rows of x (N, d), in blocks of rows: a pooled h of 10 rooms has 24,010 points,
    whose full difference array would take 14 GB."""
    x = np.unique(np.asarray(x, float), axis=0)
    return max((float(cdist(x[i : i + rows], x).max()) for i in range(0, len(x), rows)), default=0.0)


def embedding_2d_figure(results: dict, embedding: dict):
    """Figure 2b flat: the drawn run's h on its two main axes (dots) over the projected positions A p + b (rings), same
    frame.

    A panel says whether its h is flat (results.FLAT): only then do the two axes show all of h. Each panel is scaled so
    that its projected positions span one unit (their largest distance),
    so the panels share axes whatever the units of each mode's h.
    """
    p = embedding["p"]
    modes = _modes(results, embedding)
    fig, axes = plt.subplots(
        1,
        len(modes),
        figsize=(max(3.4 * len(modes), 4.6), 4.0),
        squeeze=False,
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    for ax, mode in zip(axes[0], modes):
        h = np.asarray(embedding[mode], float)
        q = np.asarray(embedding[f"q_{mode}"], float)
        centre, axes2 = principal_axes(h)
        unit = max(diameter(q), 1e-12)
        hh, qq = (h - centre) @ axes2.T / unit, (q - centre) @ axes2.T / unit
        ax.scatter(qq[:, 0], qq[:, 1], s=60, facecolors="none", edgecolors="red", linewidths=0.9, zorder=1)
        dots = ax.scatter(hh[:, 0], hh[:, 1], s=3, c=np.asarray(p[:, 0]), cmap="viridis", alpha=0.6, zorder=2)
        ax.set_title(_panel_title(_drawn(results, embedding, mode)), fontsize=8)
        ax.set_aspect("equal", adjustable="box")
        ax.tick_params(labelsize=6)
        ax.set_xlabel("h, first main axis", fontsize=7)
    axes[0, 0].set_ylabel("h, second main axis", fontsize=7)
    bar = fig.colorbar(dots, ax=axes[0].tolist(), shrink=0.8, pad=0.01)
    bar.set_label("sensor's true x (m)", fontsize=7)
    bar.ax.tick_params(labelsize=6)
    fig.suptitle(
        f"{_whose(results, embedding)} h on its two main axes (dots) and the positions mapped into h (red rings);\n"
        f"scale: the positions' largest distance = 1; {FLAT_NOTE}",
        fontsize=8,
    )
    return fig


def yaw_figure(results: dict, embedding: dict):
    """A turning camera: the drawn run's h on its main axes coloured by the camera's yaw; its third axis against the
    yaw."""
    yaw = np.asarray(embedding["yaw"], float)
    modes = _modes(results, embedding)
    fig, axes = plt.subplots(2, len(modes), figsize=(3.4 * len(modes), 6.4), squeeze=False)
    for k, mode in enumerate(modes):
        h = np.asarray(embedding[mode], float)
        centre, main = principal_axes(h, min(3, h.shape[1]))
        hh = (h - centre) @ main.T
        ax = axes[0, k]
        ax.scatter(hh[:, 0], hh[:, 1], s=3, c=yaw, cmap="twilight", vmin=-np.pi, vmax=np.pi, alpha=0.6)
        ax.set_aspect("equal", adjustable="datalim")
        rec = _drawn(results, embedding, mode)
        ax.set_title(
            f"{mode}, run {rec['run']}: R2 position {rec['r2_position']:.2f}, pose {rec['r2_pose']:.2f}", fontsize=8
        )
        ax.set_xlabel("h, first main axis", fontsize=7)
        ax.set_ylabel("h, second main axis", fontsize=7)
        ax = axes[1, k]
        if hh.shape[1] >= 3:
            ax.scatter(yaw, hh[:, 2], s=2, c=np.asarray(embedding["p"])[:, 0], cmap="viridis", alpha=0.5)
        ax.set_xlabel("camera yaw (rad)", fontsize=7)
        ax.set_ylabel("h, third main axis", fontsize=7)
        for a in axes[:, k]:
            a.tick_params(labelsize=6)
    fig.suptitle(
        f"A turning camera. {_whose(results, embedding)} h coloured by yaw (top); h's third axis against yaw, "
        "coloured by x (bottom)",
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def profiles_figure(results: dict):
    """D as a function of alpha per mode: median over runs and the interquartile band."""
    alphas = np.asarray(results["alphas"])
    fig, ax = plt.subplots(figsize=(4.5, 3.2))
    for mode, prof in _by_mode(results, "profile").items():
        med, lo, hi = np.median(prof, 0), np.quantile(prof, 0.25, 0), np.quantile(prof, 0.75, 0)
        ax.plot(alphas, med, color=COLOURS.get(mode), label=mode)
        ax.fill_between(alphas, lo, hi, color=COLOURS.get(mode), alpha=0.2)
    ax.set_xlabel(r"$\alpha$")
    ax.set_ylabel(r"$D_\alpha$")
    ax.set_yscale("log")
    ax.legend(fontsize=8)
    ax.set_title("Dissimilarity profiles (median, quartiles)", fontsize=9)
    return fig


def spectra_figure(results: dict):
    """Singular values of the embeddings h (beside the positions p's) and of the predictor's first-layer weights on h_t,
    h_t+1; the legend gives each mode's median estimated dimension of h (the count over a tenth of the first, the
    participation ratio)."""
    fig, axes = plt.subplots(1, 3, figsize=(9, 2.8))
    dims = {
        m: (
            np.median([r["dim_h_count"] for r in results["runs"] if r["mode"] == m]),
            np.median([r["dim_h_pr"] for r in results["runs"] if r["mode"] == m]),
        )
        for m in _by_mode(results, "sv_h")
        if results["runs"] and "dim_h_pr" in results["runs"][0]
    }
    for ax, key, title in zip(
        axes, ("sv_h", "sv_w_t", "sv_w_tp1"), ("embedding h", "weights on h_t", "weights on h_t+1")
    ):
        if not _by_mode(results, key):
            ax.text(
                0.5,
                0.5,
                "not recorded: the network gives\nno weights on h, or the objective\ndoes not train them",
                ha="center",
                va="center",
                fontsize=8,
                transform=ax.transAxes,
            )
            x = np.arange(1, 2)
        for mode, sv in _by_mode(results, key).items():
            sv = sv / np.maximum(sv[:, :1], 1e-30)
            x = np.arange(1, sv.shape[1] + 1)
            label = (
                f"{mode}: dim {dims[mode][0]:.0f}, PR {dims[mode][1]:.2f}" if key == "sv_h" and mode in dims else mode
            )
            ax.plot(x, np.median(sv, 0), "o-", color=COLOURS.get(mode), label=label, ms=3)
            ax.fill_between(x, np.quantile(sv, 0.25, 0), np.quantile(sv, 0.75, 0), color=COLOURS.get(mode), alpha=0.2)
        sv_p = _by_mode(results, "sv_p") if key == "sv_h" else {}
        if sv_p:
            rec = next(r for r in results["runs"] if "sv_p" in r)
            sv = np.asarray(rec["sv_p"]) / max(rec["sv_p"][0], 1e-30)
            ax.plot(
                np.arange(1, sv.size + 1),
                sv,
                "k--",
                lw=1,
                ms=3,
                marker="s",
                label=f"p: dim {rec['dim_p_count']}, PR {rec['dim_p_pr']:.2f}",
            )
        ax.set_xticks(x)
        ax.set_title(f"singular values: {title}", fontsize=9)
        ax.set_ylim(0, 1.05)
        ax.set_xlabel("index", fontsize=8)
    axes[0].set_ylabel("over the largest (median, quartiles)", fontsize=8)
    axes[0].legend(fontsize=6 if "sv_p" in (results["runs"] or [{}])[0] else 8)
    return fig


def distances_figure(results: dict, embedding: dict, n_pairs: int = 20_000):
    """The drawn runs: distances between h's against distances between the projected positions, each over its max.

    D_0 is the mean distance of these points from the diagonal; D_10 weights the short p distances.
    """
    p = embedding["p"]
    modes = _modes(results, embedding)
    fig, axes = plt.subplots(
        1, len(modes), figsize=(max(3.2 * len(modes), 5.2), 3.6), squeeze=False, layout="constrained"
    )
    rng = np.random.default_rng(0)
    n = p.shape[0]
    i, j = rng.integers(0, n, (2, n_pairs))
    keep = i != j
    i, j = i[keep], j[keep]
    for ax, mode in zip(axes[0], modes):
        h = np.asarray(embedding[mode])
        q = np.asarray(embedding[f"q_{mode}"])
        dh = np.linalg.norm(h[i] - h[j], axis=1)
        dq = np.linalg.norm(q[i] - q[j], axis=1)
        ax.scatter(dq / dq.max(), dh / dh.max(), s=1, alpha=0.15, color=COLOURS.get(mode, "k"), rasterized=True)
        ax.plot([0, 1], [0, 1], "k--", lw=0.8)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_xlabel("d(p_i, p_j) (projected)", fontsize=8)
        ax.set_title(_panel_title(_drawn(results, embedding, mode), with_flat=False), fontsize=8)
    axes[0, 0].set_ylabel("d(h_i, h_j)", fontsize=8)
    whose = _whose(results, embedding).removesuffix(":").removesuffix("'s")
    gap = " " if len(modes) > 1 else "\n"  # one panel: the title in two lines, so that it fits above it
    fig.suptitle(
        f"Pairwise distances, {whose[0].lower() + whose[1:]}{gap}({len(i):,} random pairs of grid states), each over"
        " its max",
        fontsize=8,
    )
    return fig


PATH_FILE = "path_run0.npz"  # lifetime.PATH_RUN0 (this module imports no JAX)


def _path_d0(runs: list[dict], mode: str) -> tuple[np.ndarray, np.ndarray]:
    """The epochs of a scheduled sweep's path and every run's D0 at them (runs x epochs)."""
    recs = [r for r in runs if r["mode"] == mode and "path_D0" in r]
    return np.asarray(recs[0]["path_epochs"]), np.array(
        [[np.nan if x is None else x for x in r["path_D0"]] for r in recs], float
    )


def _onto_p(h: np.ndarray, p: np.ndarray) -> np.ndarray:
    """h mapped onto the positions by the least-squares affine fit A h + b (in metres, as the metric's fit)."""
    x = np.concatenate([h, np.ones((len(h), 1))], 1)
    return x @ np.linalg.lstsq(x, p, rcond=None)[0]


def lifetime_figure(settings: dict[str, tuple[list[dict], dict]], mode: str = "nominal"):
    """h through a switch of worlds: each setting's D0 along its epochs (median and quartiles over the runs, the switch
    dashed), and run 0's h at the switch, one and five epochs after it and at the end, mapped onto p by the affine fit
    (dots coloured by the position's angle about the workspace's centre: a torn or folded h mixes the colours)."""
    labels = list(settings)
    first = settings[labels[0]][1]
    epochs_all, switch = np.asarray(first["epochs"]), int(first["switch"])
    picks = [e for e in (switch, switch + 1, switch + 5, int(epochs_all[-1])) if e in epochs_all]
    fig = plt.figure(figsize=(2.3 * len(picks), 2.6 + 2.3 * len(labels)))
    grid = fig.add_gridspec(1 + len(labels), len(picks), height_ratios=[1.3] + [1] * len(labels))
    top = fig.add_subplot(grid[0, :])
    colours = plt.get_cmap("tab10")
    for k, label in enumerate(labels):
        epochs, d0 = _path_d0(settings[label][0], mode)
        med, q25, q75 = (np.nanquantile(d0, q, axis=0) for q in (0.5, 0.25, 0.75))
        top.plot(epochs, med, "o-", ms=2.5, lw=1.2, color=colours(k), label=f"{label} ({len(d0)} runs)")
        top.fill_between(epochs, q25, q75, color=colours(k), alpha=0.2, lw=0)
    top.axvline(switch, color="k", ls="--", lw=0.8)
    low, high = top.get_ylim()
    if low > 0 and high / low > 3:
        top.set_yscale("log")
    top.text(switch, top.get_ylim()[1], " the switch", fontsize=7, va="top")
    top.set_xlabel("epoch", fontsize=7)
    top.set_ylabel(f"D0 of {mode}'s h (median, quartiles)", fontsize=7)
    top.tick_params(which="both", labelsize=6)
    top.legend(fontsize=6, loc="upper right", ncol=2)
    for row, label in enumerate(labels, start=1):
        runs, path = settings[label]
        epochs, p = np.asarray(path["epochs"]), np.asarray(path["p"], float)[:, :2]
        centre = p.mean(0)
        angle = np.arctan2(p[:, 1] - centre[1], p[:, 0] - centre[0])
        run0 = {r["run"]: r for r in runs if r["mode"] == mode}.get(0, {})
        for col, epoch in enumerate(picks):
            ax = fig.add_subplot(grid[row, col])
            i = int(np.flatnonzero(epochs == epoch)[0])
            q = _onto_p(np.asarray(path[mode][i], float), np.asarray(path["p"], float))[:, :2]
            ax.scatter(p[:, 0], p[:, 1], s=14, facecolors="none", edgecolors="0.8", linewidths=0.5)
            ax.scatter(q[:, 0], q[:, 1], s=2, c=angle, cmap="hsv", alpha=0.7)
            d0 = run0.get("path_D0", [None] * len(epochs))[i]
            when = "switch" if epoch == switch else f"switch + {epoch - switch}" if epoch - switch <= 5 else "end"
            ax.set_title(f"{label}, epoch {epoch} ({when})" + (f"\nD0 {d0:.4f}" if d0 is not None else ""), fontsize=7)
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle(
        "h through the switch of worlds. Top: D0 over the runs. Below: run 0's h mapped onto the sensor's positions by "
        "the affine fit\n(dots, coloured by the position's angle about the centre) over the positions themselves (grey "
        "rings), seen from above",
        fontsize=8,
    )
    fig.tight_layout()
    return fig


def save_all(out: Path, results: dict, embedding: dict) -> list[Path]:
    """Write every figure of a sweep into out (path.png too where a schedule left h's path)."""
    written = [
        save(dissimilarity_figure(results), out / "dissimilarity.png"),
        save(profiles_figure(results), out / "profiles.png"),
        save(spectra_figure(results), out / "spectra.png"),
    ]
    if _modes(results, embedding) and "p" in embedding:
        written.append(save(embedding_figure(results, embedding), out / "embedding.png"))
        written.append(save(embedding_2d_figure(results, embedding), out / "embedding_2d.png"))
        written.append(save(distances_figure(results, embedding), out / "distances.png"))
        if "yaw" in embedding and all("r2_pose" in r for r in results["runs"]):
            written.append(save(yaw_figure(results, embedding), out / "embedding_yaw.png"))
    if (out / PATH_FILE).is_file() and results["runs"] and "path_D0" in results["runs"][0]:
        with np.load(out / PATH_FILE) as z:
            path = dict(z)
        if int(path["switch"]) >= 0:
            for mode in results["config"]["modes"][:1]:
                written.append(
                    save(lifetime_figure({results["experiment"]: (results["runs"], path)}, mode), out / "path.png")
                )
    return written


def main(argv: list[str] | None = None) -> int:
    """Command line entry point: redraw a sweep's figures from its files."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.plots", description=main.__doc__)
    parser.add_argument("folder", type=Path, help="a sweep's output folder (with results.json)")
    args = parser.parse_args(argv)
    if not (args.folder / "results.json").is_file():
        print(f"error: {args.folder}: no results.json", file=sys.stderr)
        return 2
    for path in save_all(args.folder, *load(args.folder)):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

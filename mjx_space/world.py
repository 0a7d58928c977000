"""`python -m mjx_space.world`: pictures of a room and of what the agent sees in the three modes, or (--stats) its image
statistics."""

from __future__ import annotations

import argparse
import io
import json
import sys
from pathlib import Path

import jax
import mujoco
import numpy as np
from matplotlib.figure import Figure
from matplotlib.image import imsave

from mjx_space.body import Body, body_model, motor_to_qpos, sensor_position
from mjx_space.camera import render, render_view
from mjx_space.choices import CAMERA_YAWS, LOOKS, MODES, SHADINGS, WORLDS
from mjx_space.devices import use_cpu_cores
from mjx_space.ether import sense
from mjx_space.explore import explore
from mjx_space.files import atomic_write
from mjx_space.imagestats import format_statistics, image_statistics
from mjx_space.room import HALF_SIZE, Style, sample_room
from mjx_space.room_mjcf import room_to_mjcf
from mjx_space.scene import EYE_HEIGHT, FOVY_DEG, SensorPose


def overview(room, resolution: int = 256) -> np.ndarray:
    """A wide view from above a corner of the room, through the same ray caster (uint8 RGB)."""
    eye = (-HALF_SIZE + 0.3, -HALF_SIZE + 0.3, 5.5)
    return np.asarray(render_view(room, eye, (0.6, 0.6, 0.0), resolution=resolution, fovy_deg=68.0))


def ether_map(field, resolution: int = 160) -> np.ndarray:
    """The ether seen from above: the colour of the agent's first pixel at every position (yaw 0), uint8 RGB."""
    c = np.linspace(-HALF_SIZE, HALF_SIZE, resolution, dtype=np.float32)
    x, y = np.meshgrid(c, -c)
    s = np.asarray(sense(field, np.stack([x, y], -1)))
    return s[:, :, 0, 0, :]


def rooms_figure(seed: int = 0, n_rooms: int = 10, n_views: int = 10, style: Style = Style(), world: str = "room"):
    """A matplotlib Figure: n_rooms rooms (rows), n_views random nominal sensations each, as the agent sees them."""

    _, data = explore(
        jax.random.key(seed), n_rooms=n_rooms, n_transitions=n_views, modes=("nominal",), style=style, world=world
    )
    s = np.asarray(data.s_t[0]).reshape(n_rooms, n_views, 16, 16, 3)
    fig = Figure(figsize=(n_views * 0.62, n_rooms * 0.62 + 0.35))
    axes = fig.subplots(n_rooms, n_views, squeeze=False)
    for i in range(n_rooms):
        for j in range(n_views):
            axes[i, j].imshow(s[i, j], interpolation="nearest")
            axes[i, j].set_axis_off()
    what = (
        f"look {style.look}, detail {style.texture_detail:g}, {style.shading} shading"
        if world == "room"
        else "the ether"
    )
    fig.suptitle(f"{n_rooms} rooms (rows), {n_views} random sensations each (16 x 16): {what}", fontsize=8)
    fig.subplots_adjust(
        left=0.01, right=0.99, bottom=0.01, top=1 - 0.3 / (n_rooms * 0.62 + 0.35), wspace=0.08, hspace=0.08
    )
    return fig


TOP = 20.0  # metres: the map's eye above the room's centre (nearly orthographic)


def top_view(room, resolution: int = 384) -> tuple[np.ndarray, float]:
    """The room seen straight down from TOP metres (uint8 RGB, north up) and the metres it spans at the floor."""
    span = 2 * HALF_SIZE + 0.2
    fovy = float(np.degrees(2 * np.arctan(span / 2 / TOP)))
    img = np.asarray(render_view(room, (0.0, -1e-4, TOP), (0.0, 0.0, 0.0), resolution=resolution, fovy_deg=fovy))
    return img, span


def arm_points(m: np.ndarray, base_xy: np.ndarray, body: Body) -> np.ndarray:
    """The world (x, y, z) of the body's links, from the base out to the sensor, by MuJoCo's own kinematics
    (mj_kinematics on the agent's model): what the map draws as the arm."""

    model = body_model(body)
    data = mujoco.MjData(model)
    data.qpos[:] = np.asarray(
        motor_to_qpos(np.asarray(m, np.float32)[None], np.asarray(base_xy, np.float32)[None], body)
    )[0]
    mujoco.mj_kinematics(model, data)
    links = np.asarray(data.xpos[1:], float)
    if body.mjcf is not None:  # a file's body has no base joint: the base is added to its positions
        links = links + np.r_[base_xy, body.mjcf.height]
    sensor = np.asarray(sensor_position(np.asarray(m, np.float32)[None], np.asarray(base_xy, np.float32), body))[0]
    sensor = np.r_[sensor, EYE_HEIGHT] if sensor.shape[0] == 2 else sensor
    return np.vstack([np.r_[base_xy, 0.0], links, sensor])


def agent_figure(
    seed: int = 0, m=(0.35, -0.45, 0.6, 0.0), base_xy=(-0.8, -0.6), style: Style = Style(), body: Body = Body()
):
    """A matplotlib Figure of the agent in a room: the room from above with the base, the arm (MuJoCo's kinematics), the
    camera and its field of view, a 1 m scale bar; beside it the 16 x 16 picture the camera takes there."""

    room = sample_room(jax.random.key(seed), style=style)
    img, span = top_view(room)
    pts = arm_points(np.asarray(m, float), np.asarray(base_xy, float), body)
    eye = pts[-1]
    view = np.asarray(
        render(
            room,
            SensorPose(
                np.asarray(eye[None, :2], np.float32),
                None if body.dim_p == 2 else np.asarray(eye[None, 2], np.float32),
                None,
            ),
            resolution=16,
        )
    )[0]
    fig = Figure(figsize=(8.6, 4.6))
    ax, ax_view = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.0, 0.78]})
    half = span / 2
    ax.imshow(img, extent=(-half, half, -half, half))
    ax.plot(pts[:-1, 0], pts[:-1, 1], "-", color="white", lw=4, solid_capstyle="round", zorder=3)
    ax.plot(pts[:-1, 0], pts[:-1, 1], "-o", color="black", lw=1.6, ms=4, zorder=4)
    ax.plot(*pts[0, :2], "s", color="white", mec="black", ms=11, zorder=5, label="base (hops: anywhere in the room)")
    reach = 2.2
    half_fov = np.deg2rad(FOVY_DEG) / 2
    wedge = np.array(
        [
            eye[:2],
            eye[:2] + reach * np.array([np.cos(half_fov), np.sin(half_fov)]),
            eye[:2] + reach * np.array([np.cos(half_fov), -np.sin(half_fov)]),
        ]
    )
    ax.fill(
        wedge[:, 0],
        wedge[:, 1],
        color="yellow",
        alpha=0.28,
        zorder=2,
        label="the camera's field of view (70 deg, along +x)",
    )
    ax.plot(
        *eye[:2],
        "o",
        color="yellow",
        mec="black",
        ms=9,
        zorder=6,
        label=f"camera at {eye[2]:.1f} m, pitched down 36 deg",
    )
    x0, y0 = -half + 0.35, -half + 0.35
    ax.plot([x0, x0 + 1.0], [y0, y0], color="white", lw=5, solid_capstyle="butt", zorder=6)
    ax.plot([x0, x0 + 1.0], [y0, y0], color="black", lw=2, solid_capstyle="butt", zorder=7)
    ax.text(
        x0 + 0.5,
        y0 + 0.12,
        "1 m",
        ha="center",
        va="bottom",
        fontsize=9,
        color="black",
        zorder=7,
        bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0),
    )
    ax.set_xlim(-half, half)
    ax.set_ylim(-half, half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.9)
    ms = ", ".join(f"{v:+.2f}" for v in np.asarray(m, float))
    ax.set_title(f"the agent in a room, from above: m = ({ms})", fontsize=9)
    ax_view.imshow(view, interpolation="nearest")
    ax_view.set_xticks([])
    ax_view.set_yticks([])
    ax_view.set_title("s: what the camera sees there (16 x 16 x 3)", fontsize=9)
    fig.tight_layout()
    return fig


def save_pictures(
    out: Path, seed: int = 0, n_pairs: int = 4, style: Style = Style(), body: Body = Body(), world: str = "room"
) -> list[Path]:
    """Write overview.png, sensations.png, rooms.png (ten rooms as the agent sees them) and, for a room, room.xml and
    agent.png (the agent in the room from above, and what it sees) into out.

    For the ether, overview.png is a map of the field (`ether_map`); a turning camera shows its
    yaw in the sensations' titles.
    """

    out.mkdir(parents=True, exist_ok=True)
    rooms, data = explore(jax.random.key(seed), n_rooms=1, n_transitions=n_pairs, style=style, body=body, world=world)
    room = jax.tree.map(lambda x: x[0], rooms)
    written = []

    buf = io.BytesIO()
    imsave(buf, ether_map(room) if world == "ether" else overview(room), format="png")
    written.append(atomic_write(out / "overview.png", buf.getvalue()))

    fig = Figure(figsize=(2 * n_pairs * 1.3, len(MODES) * 1.55))  # no pyplot: the caller's backend is left alone
    axes = fig.subplots(len(MODES), 2 * n_pairs)
    for row, mode in enumerate(MODES):
        for j in range(n_pairs):
            for k, (s, p, b, turn, yaw) in enumerate(
                [
                    (data.s_t, data.p_t, data.base_t, data.turn_t, data.yaw_t),
                    (data.s_tp1, data.p_tp1, data.base_tp1, data.turn_tp1, data.yaw_tp1),
                ]
            ):
                ax = axes[row, 2 * j + k]
                ax.imshow(np.asarray(s[row, j]).reshape(16, 16, 3), interpolation="nearest")
                ax.set_xticks([])
                ax.set_yticks([])
                t = float(turn[row, j])
                px, py = np.asarray(p[row, j], float)
                eye = np.asarray(b[row, j]) + [np.cos(t) * px - np.sin(t) * py, np.sin(t) * px + np.cos(t) * py]
                heading = (
                    f" {np.degrees(np.angle(np.exp(1j * (t + float(yaw[row, j]))))):+.0f}deg" if body.turns else ""
                )
                ax.set_title(f"{'t' if k == 0 else 't+1'} ({eye[0]:+.1f},{eye[1]:+.1f}){heading}", fontsize=6)
            axes[row, 2 * j].set_ylabel(mode if j == 0 else "", fontsize=8)
    what = "senses in the ether (16 x 16 x 3 values)" if world == "ether" else "sees (16 x 16)"
    where = "eye position and heading" if body.turns else "eye position"
    fig.suptitle(f"What the agent {what}: pairs s_t, s_t+1; {where} in the title", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, dpi=150, format="png")
    written.append(atomic_write(out / "sensations.png", buf.getvalue()))

    buf = io.BytesIO()
    rooms_figure(seed, style=style, world=world).savefig(buf, dpi=100, format="png")
    written.append(atomic_write(out / "rooms.png", buf.getvalue()))

    if world == "room":
        written.append(atomic_write(out / "room.xml", room_to_mjcf(room)))
        buf = io.BytesIO()
        agent_figure(seed, style=style, body=body, m=(0.35, -0.45, 0.6) + (0.0,) * (body.n_motors - 3)).savefig(
            buf, dpi=100, format="png"
        )
        written.append(atomic_write(out / "agent.png", buf.getvalue()))
    return written


def save_statistics(out: Path, style: Style, world: str, seed: int, n_rooms: int, n_positions: int) -> Path:
    """Write the world's image statistics (`mjx_space.imagestats`) to out/image_stats.json and print their table."""

    stats = image_statistics(style, n_rooms=n_rooms, n_positions=n_positions, seed=seed, world=world)
    out.mkdir(parents=True, exist_ok=True)
    print(format_statistics([(f"{style.look}, detail {style.texture_detail:g}, {style.shading} shading", stats)]))
    return atomic_write(out / "image_stats.json", json.dumps(stats, indent=1) + "\n")


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(prog="python -m mjx_space.world", description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("out/world"), help="output folder")
    parser.add_argument("--seed", type=int, default=0, help="PRNG seed of the rooms and the moves")
    parser.add_argument("--look", choices=LOOKS, default="reference", help="floor and wall colours")
    parser.add_argument(
        "--texture-detail",
        type=float,
        default=1.0,
        help="world-fixed fine detail, relative to the reference's (0: none)",
    )
    parser.add_argument("--shading", choices=SHADINGS, default="reference", help="the light model")
    parser.add_argument("--world", choices=WORLDS, default="room", help="rendered rooms or the picture-free ether")
    parser.add_argument(
        "--camera-yaw", choices=CAMERA_YAWS, default="fixed", help="a fixed camera or one the wrist's motor turns"
    )
    parser.add_argument("--n-joints", type=int, default=3, help="arm segments (1.5 m in all)")
    stats = parser.add_argument_group("image statistics (instead of pictures)")
    stats.add_argument(
        "--stats", action="store_true", help="write image_stats.json: how the pictures change with position"
    )
    stats.add_argument("--rooms", type=int, default=10, help="rooms measured (default 10)")
    stats.add_argument("--positions", type=int, default=300, help="eye positions per room (default 300)")
    args = parser.parse_args(argv)
    if args.n_joints < 1:
        parser.error(f"--n-joints: expected an integer >= 1, got {args.n_joints}")
    for flag, value in (("--rooms", args.rooms), ("--positions", args.positions)):
        if value < 1:
            parser.error(f"{flag}: expected an integer >= 1, got {value}")
    try:
        style = Style(look=args.look, texture_detail=args.texture_detail, shading=args.shading)
    except ValueError as e:
        parser.error(str(e).replace("texture_detail", "--texture-detail"))
    use_cpu_cores()
    if args.stats:
        print(save_statistics(args.out, style, args.world, args.seed, args.rooms, args.positions))
        return 0
    body = Body(n_joints=args.n_joints, camera_yaw=args.camera_yaw)
    for path in save_pictures(args.out, args.seed, style=style, body=body, world=args.world):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())

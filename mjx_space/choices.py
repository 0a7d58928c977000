"""The choices a config picks from, the limits the modules share, the exit codes and `ConfigError`: a leaf.

Every module of the package may import this one; it imports nothing of the package (the import-linter contract in
pyproject.toml), so that the schema (`config`) and the modules that run it (`motors`, `room`, `explore`, ...) take their
names from one place without importing each other."""

MODES = ("nominal", "static", "dynamic")
ACTIVATIONS = ("selu", "relu")
PRECISIONS = ("float32", "bfloat16")
PRECISION_CHOICES = ("auto", *PRECISIONS)  # auto: the faster of the two on this machine (devices.precision_for)
INITS = ("torch", "lecun")
MOTOR_INPUTS = ("reference", "paper", "unwrapped", "cos_sin")
STATIC_BASES = ("room", "origin")
LOOKS = ("reference", "plain", "checker")
SHADINGS = ("reference", "phong")
OBJECTS = ("balanced", "replacement")
CAMERA_YAWS = ("fixed", "motor")
WORLDS = ("room", "ether")
ARMS = ("planar", "vertical")
WORLD_KEYS = (
    "look",
    "texture_detail",
    "shading",
    "objects",
    "room_seed",
    "world",
    "warp",
)  # what a schedule's phase may change

READS = ("m", "s")  # what an objective reads h from: the motor state (the network's encode) or a sensation
ENCODER_HIDDEN = (150, 100, 50)  # the reference's hidden widths, m -> h
PREDICTOR_HIDDEN = (200, 150, 100)  # and (h_t, h_t+1, s_t) -> s_t+1

MAX_GRID = 50_000  # evaluation grid states of a lattice: the metric's pairs grow as the square
QMC_POINTS = 4096  # beyond MAX_GRID, the grid is this many scrambled Sobol' points (a power of 2)
LIFT_MAX = 0.4  # metres: a lift keeps the sensor between the objects' tops (0.9 m) and the walls' (2 m) around 1.6 m
HOP_Z_MAX = 0.4  # metres: as the lift, for a flying base's heights
WARP_MAX = 6.3  # radians: the warp's turn at the room's centre, up to a full turn (mjx_space.warp)


# The commands' exit codes (sweep, study): 0 done; a bug or a plugin's failure, a bad input, a NaN, a failed write.
EXIT_FAILED, EXIT_CONFIG, EXIT_DIVERGED, EXIT_WRITE = 1, 2, 3, 4


class ConfigError(ValueError):
    """A configuration that cannot be run; the message names the key and what it accepts."""


def first_line(e: BaseException) -> str:
    """An exception as one line, `Type: its message's first line`, for the one-line errors the commands print."""
    return f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"

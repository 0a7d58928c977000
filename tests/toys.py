"""The one toy config of the tests that sweep or run a study: every test that needs no sizes of its own takes it, so
that its compiled programs (the exploration, `start`, a one-epoch training chunk, the metric) are compiled once for
the whole suite and read from the compilation cache by every other test and subprocess.

A cold cache compiles each distinct exploration in 11-15 s and `start` and a training chunk in 5-12 s each on two EPYC
cores (`docs/development.md`); a test that changes a key that the data or the metric see (n_rooms, n_transitions,
batch_size, modes, resolution, grid_n, n_alphas, precision) pays for programs of its own; n_epochs (the learning-rate
schedule's constants) and chunk_epochs change the training chunk only; n_runs changes none (runs are trained in groups
of one per device)."""

TOY = {
    "n_runs": 2,
    "n_rooms": 2,
    "n_transitions": 128,
    "n_epochs": 2,
    "batch_size": 64,
    "chunk_epochs": 1,
    "grid_n": 3,
    "n_alphas": 3,
    "precision": "float32",
}

# Named experiments for `python -m mjx_space.sweep --experiment NAME`.
# Every key of mjx_space.config.Config may be set; `defaults` apply to all experiments.
# The Config defaults are the paper's (REFERENCE.md).
defaults:
  n_alphas: 21

experiments:
  # The paper, faithfully: 30 runs x 3 modes, 10 rooms x 10,000 transitions, 50 epochs, batch 128.
  paper:
    n_runs: 30
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 50
    batch_size: 128

  # Minutes on two cores: the paper's data (10 rooms x 10,000 transitions) for 10 of its 50 epochs
  # and 4 runs. Nominal separates clearly; see the README for what was tried and what it shows.
  quick:
    n_runs: 4
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 10
    chunk_epochs: 2

  # Ten runs on a tenth of the paper's data: paired comparisons (e.g. scripts/compare_precision.py).
  small:
    n_runs: 10
    n_rooms: 10
    n_transitions: 1000
    n_epochs: 10
    chunk_epochs: 5

  # Seconds: for tests and a first look.
  smoke:
    n_runs: 2
    n_rooms: 2
    n_transitions: 256
    n_epochs: 2
    batch_size: 64
    chunk_epochs: 1
    grid_n: 4
    n_alphas: 5

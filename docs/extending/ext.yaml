experiments:
  quick_procrustes:
    plugins: [procrustes.py]
    measures: [procrustes]
    n_runs: 12
    n_rooms: 10
    n_transitions: 5000
    n_epochs: 10
    chunk_epochs: 5
    precision: float32
  quick_wide:
    plugins: [wide_net.py, procrustes.py]
    network: wide
    measures: [procrustes]
    n_runs: 12
    n_rooms: 10
    n_transitions: 5000
    n_epochs: 10
    chunk_epochs: 5
    precision: float32

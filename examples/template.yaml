experiments:
  template:
    plugins: [template.py]
    network: my_network
    modes: [nominal, my_exploration]
    world: my_world
    measures: [my_measure]
    objective: my_objective
    n_runs: 2
    n_rooms: 1
    n_transitions: 256
    n_epochs: 1
    batch_size: 64
    grid_n: 4
    n_alphas: 3

# The study runner's cost (docs/studies.md): two settings of 2 runs at a small size, timed in one sitting.
experiments:
  timing: {n_runs: 2, n_rooms: 4, n_transitions: 2000, n_epochs: 4, chunk_epochs: 2, precision: float32}
studies:
  timing:
    baseline: timing
    runs: 2
    settings:
      default: {}
      h4: {dim_h: 4}
    claims:
      - {measure: D0, a: h4/nominal, b: default/nominal, direction: at_most, margin: 1.25}

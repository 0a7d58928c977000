# Named experiments for `python -m mjx_space.sweep --experiment NAME`.
# Every key of mjx_space.config.Config may be set; `defaults` apply to all experiments.
# The Config defaults are the experiment the paper's reference code ran, which differs from the
# paper's text in places (docs/reference.md; `paper_4d` is the text's motor input): the 5-D motor input, PyTorch's initialisation, static's base at the origin, the reference's look
# (per-room floor and wall colours, world-fixed fine detail, its shading); products in the faster
# precision here (`precision: auto`: bfloat16 with float32 accumulation on AMX CPUs and GPUs, float32,
# the reference's, on other CPUs; set `precision: float32` or `bfloat16` to choose).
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

  # The paper's sweep with the 4-D motor state its text describes instead of the reference's 5-D vector.
  paper_4d:
    n_runs: 30
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 50
    batch_size: 128
    motor_input: paper

  # 12 runs on half of the paper's data, 10 epochs: a first look at the paper's orderings
  # (docs/quick.md gives its time on each CPU and which claims are shown at this size).
  quick:
    n_runs: 12
    n_rooms: 10
    n_transitions: 5000
    n_epochs: 10
    chunk_epochs: 5

  # `quick` with a real robot's arm: dm-control's Kinova Jaco (`pip install "mjx_space[robots]"`), the sensor at its wrist,
  # its six joints the motors (7^6 states: the grid is 4096 Sobol' states), hung 0.9 m above the floor, the shoulder and
  # the elbow limited so that the wrist stays between the objects' tops and the walls' (docs/dimension.md).
  quick_jaco:
    n_runs: 12
    n_rooms: 10
    n_transitions: 5000
    n_epochs: 10
    chunk_epochs: 5
    n_distractors: 0
    body:
      mjcf: package:dm_control/third_party/kinova/jaco_arm.xml
      sensor: wristsite
      joints: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
      ranges: [[-3.14159265, 3.14159265], [2.0, 4.3], [1.0, 5.3], [-3.14159265, 3.14159265], [-3.14159265, 3.14159265], [-3.14159265, 3.14159265]]
      height: 0.9

  # The paper's data for 10 of its 50 epochs, 4 runs.
  medium:
    n_runs: 4
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 10
    chunk_epochs: 2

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

  # The robustness study (the study `robustness` below, docs/robustness/): one knob changed from the
  # defaults at the paper's data size, 10 runs each; the baseline is the first 10 runs of `paper`.
  robust_dim_h2: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, dim_h: 2}
  robust_dim_h4: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, dim_h: 4}
  robust_dim_h6: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, dim_h: 6}
  robust_dim_h10: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, dim_h: 10}
  # More or fewer joints and distractors: the grid keeps 7 values per component up to 4 motors,
  # 5 values for 6 motors (15,625 states; 7 would give 117,649).
  robust_n_joints_2: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, n_joints: 2}
  robust_n_joints_5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, n_joints: 5, grid_n: 5}
  robust_n_distractors_0: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, n_distractors: 0}
  robust_n_distractors_3: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, n_distractors: 3, grid_n: 5}
  # A camera that turns with the arm (5 motors: 16,807 grid states); D also against (x, y, r cos yaw, r sin yaw).
  robust_camera_yaw_motor: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, camera_yaw: motor}
  robust_camera_yaw_motor_dim_h4: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, camera_yaw: motor, dim_h: 4}
  robust_camera_yaw_motor_still_base: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, camera_yaw: motor, turn_base: false}
  robust_world_ether: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, world: ether}
  robust_noise_motor_0.05: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, noise_motor: 0.05}
  robust_noise_motor_0.2: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, noise_motor: 0.2}
  robust_noise_sensor_0.1: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, noise_sensor: 0.1}
  robust_noise_sensor_0.5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, noise_sensor: 0.5}

  # The dimension study (docs/dimension.md, docs/dimension/): the sensor in a plane or in 3-D, full size, 10 runs each,
  # every body with 4 motors so that one seed gives paired runs (the planar arm's 4th motor is a distractor).
  # float32 whatever the CPU, so that runs made on another machine still pair.
  dim_planar: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, precision: float32}
  dim_lift: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, lift: 0.2, n_distractors: 0, precision: float32}
  dim_vertical: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, arm: vertical, precision: float32}
  dim_flying: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, lift: 0.2, n_distractors: 0, hop_z: 0.15, precision: float32}
  dim_planar_h5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, dim_h: 5, precision: float32}
  dim_lift_h5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, lift: 0.2, n_distractors: 0, dim_h: 5, precision: float32}
  dim_vertical_h5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, arm: vertical, dim_h: 5, precision: float32}
  dim_flying_h5: {n_runs: 10, n_rooms: 10, n_transitions: 10000, n_epochs: 50, lift: 0.2, n_distractors: 0, hop_z: 0.15, dim_h: 5, precision: float32}
  # The vertical arm with its yaw stopping short of a full turn (+-2.5 rad instead of +-pi), read from the arm's own MJCF
  # file: paired with dim_vertical (same seed, the same motor draws), it tests whether that arm's h is bent by the yaw's
  # circle alone, which its h leaves open (docs/dimension.md).
  dim_vertical_arc:
    n_runs: 10
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 50
    precision: float32
    body:
      mjcf: package:mjx_space/bodies/vertical_arm.xml
      sensor: sensor
      joints: [theta1, theta2, theta3]
      ranges: [[-2.5, 2.5], [-1, 1], [-1, 1]]

  # The Jaco (quick_jaco's body) at the paper's size, float32: the body whose workspace is close to isotropic (p's
  # singular values 1 : 1.00 : 0.79) for the study dimension_estimators. Needs dm-control: pip install -e ".[robots]".
  dim_jaco:
    n_runs: 10
    n_rooms: 10
    n_transitions: 10000
    n_epochs: 50
    precision: float32
    n_distractors: 0
    body:
      mjcf: package:dm_control/third_party/kinova/jaco_arm.xml
      sensor: wristsite
      joints: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6]
      ranges: [[-3.14159265, 3.14159265], [2.0, 4.3], [1.0, 5.3], [-3.14159265, 3.14159265], [-3.14159265, 3.14159265], [-3.14159265, 3.14159265]]
      height: 0.9

# Studies: `python -m mjx_space.study NAME` runs each setting as a sweep into runs/study_NAME/LABEL and tests the claims,
# registered in the study's folder before its first run, as one Holm family (docs/studies.md).
studies:
  # The sensor in a plane or in 3-D (docs/dimension.md; its files in docs/dimension/). Claims 1-3 as docs/dimension.md
  # stated them before any result (git 9257e22); the arc's prediction before dim_vertical_arc ran (git 71d5fbe).
  dimension:
    description: "Does h take the dimension of the sensor's space when the sensor moves in 3-D? Nine bodies x dim_h, 10 paired runs."
    tables: [directions, split, wrap, height]
    figure: [sv3_sv2, dim_h_count, dim_h_affine]
    baseline: dim_planar
    runs: 10
    seed: 0
    settings:
      dim_planar: {}
      dim_lift: {experiment: dim_lift}
      dim_vertical: {experiment: dim_vertical}
      dim_flying: {experiment: dim_flying}
      dim_planar_h5: {experiment: dim_planar_h5}
      dim_lift_h5: {experiment: dim_lift_h5}
      dim_vertical_h5: {experiment: dim_vertical_h5}
      dim_flying_h5: {experiment: dim_flying_h5}
      dim_vertical_arc: {experiment: dim_vertical_arc}
    claims:
      # 1. With dim_h 3, nominal's h has a third dimension with a 3-D body and not with the planar one.
      - {measure: sv3_sv2, a: dim_lift/nominal, b: dim_planar/nominal, direction: greater, text: "claim 1"}
      - {measure: sv3_sv2, a: dim_vertical/nominal, b: dim_planar/nominal, direction: greater, text: "claim 1"}
      - {measure: sv3_sv2, a: dim_flying/nominal, b: dim_planar/nominal, direction: greater, text: "claim 1"}
      # 2. With dim_h 5, nominal's estimated dimension (the count) is higher for a 3-D body than for the planar one.
      - {measure: dim_h_count, a: dim_lift_h5/nominal, b: dim_planar_h5/nominal, direction: greater, text: "claim 2"}
      - {measure: dim_h_count, a: dim_vertical_h5/nominal, b: dim_planar_h5/nominal, direction: greater, text: "claim 2"}
      - {measure: dim_h_count, a: dim_flying_h5/nominal, b: dim_planar_h5/nominal, direction: greater, text: "claim 2"}
      # 3. The paper's orderings hold in 3-D.
      - {measure: D0, setting: [dim_lift, dim_vertical, dim_flying, dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: static, direction: less, text: "claim 3"}
      - {measure: D0, setting: [dim_lift, dim_vertical, dim_flying, dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: static, b: dynamic, direction: less, text: "claim 3"}
      - {measure: D10, setting: [dim_lift, dim_vertical, dim_flying, dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dynamic, direction: less, text: "claim 3"}
      - {measure: D10, setting: [dim_lift, dim_vertical, dim_flying, dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: static, b: dynamic, direction: less, text: "claim 3"}
      # The arc's prediction: without the yaw's circle D is lower and h closer to affine in p, in every mode.
      - {measure: D0, a: dim_vertical_arc/nominal, b: dim_vertical/nominal, direction: less, text: "arc"}
      - {measure: D0, a: dim_vertical_arc/static, b: dim_vertical/static, direction: less, text: "arc"}
      - {measure: D0, a: dim_vertical_arc/dynamic, b: dim_vertical/dynamic, direction: less, text: "arc"}
      - {measure: D10, a: dim_vertical_arc/nominal, b: dim_vertical/nominal, direction: less, text: "arc"}
      - {measure: D10, a: dim_vertical_arc/static, b: dim_vertical/static, direction: less, text: "arc"}
      - {measure: D10, a: dim_vertical_arc/dynamic, b: dim_vertical/dynamic, direction: less, text: "arc"}
      - {measure: r2_h_affine, a: dim_vertical_arc/nominal, b: dim_vertical/nominal, direction: greater, text: "arc"}
      - {measure: r2_h_affine, a: dim_vertical_arc/static, b: dim_vertical/static, direction: greater, text: "arc"}
      - {measure: r2_h_affine, a: dim_vertical_arc/dynamic, b: dim_vertical/dynamic, direction: greater, text: "arc"}
    explore:
      # Claim 1 with dim_h 5, and the count at the other thresholds (the count's verdict flips with its threshold).
      - {measure: sv3_sv2, setting: [dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dim_planar_h5/nominal, direction: greater}
      - {measure: "dim_h_count@0.05", setting: [dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dim_planar_h5/nominal, direction: greater}
      - {measure: "dim_h_count@0.2", setting: [dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dim_planar_h5/nominal, direction: greater}
      # h's part affine in p (claim 2 by the directions of space h holds), looked at after the counts were seen.
      - {measure: dim_h_affine, setting: [dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dim_planar_h5/nominal, direction: greater}
      # The flying base against the lift: does the base's vertical hop give nominal's h the height?
      - {measure: sv3_sv2, a: dim_flying/nominal, b: dim_lift/nominal, direction: greater}
      - {measure: sv3_sv2, a: dim_flying_h5/nominal, b: dim_lift_h5/nominal, direction: greater}
      - {measure: dim_h_count, a: dim_flying_h5/nominal, b: dim_lift_h5/nominal, direction: greater}
      - {measure: sv3_sv2, a: dim_flying/static, b: dim_lift/static, direction: greater}
      - {measure: sv3_sv2, a: dim_flying/dynamic, b: dim_lift/dynamic, direction: greater}
      - {measure: D0, a: dim_flying/nominal, b: dim_lift/nominal, direction: less}
      - {measure: D0, a: dim_flying/static, b: dim_lift/static, direction: less}
      - {measure: D0, a: dim_flying/dynamic, b: dim_lift/dynamic, direction: less}
      - {measure: D10, a: dim_flying/nominal, b: dim_lift/nominal, direction: less}
      - {measure: D10, a: dim_flying/static, b: dim_lift/static, direction: less}
      - {measure: D10, a: dim_flying/dynamic, b: dim_lift/dynamic, direction: less}
      - {measure: sv3_sv2, a: dim_flying_h5/static, b: dim_lift_h5/static, direction: greater}
      - {measure: sv3_sv2, a: dim_flying_h5/dynamic, b: dim_lift_h5/dynamic, direction: greater}
      - {measure: D0, a: dim_flying_h5/nominal, b: dim_lift_h5/nominal, direction: less}
      - {measure: D0, a: dim_flying_h5/static, b: dim_lift_h5/static, direction: less}
      - {measure: D0, a: dim_flying_h5/dynamic, b: dim_lift_h5/dynamic, direction: less}
      - {measure: D10, a: dim_flying_h5/nominal, b: dim_lift_h5/nominal, direction: less}
      - {measure: D10, a: dim_flying_h5/static, b: dim_lift_h5/static, direction: less}
      - {measure: D10, a: dim_flying_h5/dynamic, b: dim_lift_h5/dynamic, direction: less}
      # The planar body's orderings (Figure 2's, at this study's size).
      - {measure: D0, setting: [dim_planar, dim_planar_h5], a: nominal, b: static, direction: less}
      - {measure: D0, setting: [dim_planar, dim_planar_h5], a: static, b: dynamic, direction: less}
      - {measure: D10, setting: [dim_planar, dim_planar_h5], a: nominal, b: dynamic, direction: less}
      - {measure: D10, setting: [dim_planar, dim_planar_h5], a: static, b: dynamic, direction: less}
      # The rest of the first report's third-dimension table: the count with dim_h 3, the participation ratio, the affine part.
      - {measure: sv3_sv2, a: dim_vertical_arc/nominal, b: dim_planar/nominal, direction: greater}
      - {measure: dim_h_count, setting: [dim_lift, dim_vertical, dim_flying, dim_vertical_arc], a: nominal, b: dim_planar/nominal, direction: greater}
      - {measure: dim_h_pr, setting: [dim_lift, dim_vertical, dim_flying, dim_vertical_arc], a: nominal, b: dim_planar/nominal, direction: greater}
      - {measure: dim_h_pr, setting: [dim_lift_h5, dim_vertical_h5, dim_flying_h5], a: nominal, b: dim_planar_h5/nominal, direction: greater}
      - {measure: dim_h_affine, setting: [dim_lift, dim_vertical, dim_flying, dim_vertical_arc], a: nominal, b: dim_planar/nominal, direction: greater}
      # D higher with dim_h 5 than with dim_h 3 (same seed, same data): its direction was taken from dim_planar_h5, the first to finish.
      - {measure: D0, a: dim_planar_h5/nominal, b: dim_planar/nominal, direction: greater}
      - {measure: D0, a: dim_planar_h5/static, b: dim_planar/static, direction: greater}
      - {measure: D0, a: dim_planar_h5/dynamic, b: dim_planar/dynamic, direction: greater}
      - {measure: D10, a: dim_planar_h5/nominal, b: dim_planar/nominal, direction: greater}
      - {measure: D10, a: dim_planar_h5/static, b: dim_planar/static, direction: greater}
      - {measure: D10, a: dim_planar_h5/dynamic, b: dim_planar/dynamic, direction: greater}
      - {measure: D0, a: dim_lift_h5/nominal, b: dim_lift/nominal, direction: greater}
      - {measure: D0, a: dim_lift_h5/static, b: dim_lift/static, direction: greater}
      - {measure: D0, a: dim_lift_h5/dynamic, b: dim_lift/dynamic, direction: greater}
      - {measure: D10, a: dim_lift_h5/nominal, b: dim_lift/nominal, direction: greater}
      - {measure: D10, a: dim_lift_h5/static, b: dim_lift/static, direction: greater}
      - {measure: D10, a: dim_lift_h5/dynamic, b: dim_lift/dynamic, direction: greater}
      - {measure: D0, a: dim_vertical_h5/nominal, b: dim_vertical/nominal, direction: greater}
      - {measure: D0, a: dim_vertical_h5/static, b: dim_vertical/static, direction: greater}
      - {measure: D0, a: dim_vertical_h5/dynamic, b: dim_vertical/dynamic, direction: greater}
      - {measure: D10, a: dim_vertical_h5/nominal, b: dim_vertical/nominal, direction: greater}
      - {measure: D10, a: dim_vertical_h5/static, b: dim_vertical/static, direction: greater}
      - {measure: D10, a: dim_vertical_h5/dynamic, b: dim_vertical/dynamic, direction: greater}
      - {measure: D0, a: dim_flying_h5/nominal, b: dim_flying/nominal, direction: greater}
      - {measure: D0, a: dim_flying_h5/static, b: dim_flying/static, direction: greater}
      - {measure: D0, a: dim_flying_h5/dynamic, b: dim_flying/dynamic, direction: greater}
      - {measure: D10, a: dim_flying_h5/nominal, b: dim_flying/nominal, direction: greater}
      - {measure: D10, a: dim_flying_h5/static, b: dim_flying/static, direction: greater}
      - {measure: D10, a: dim_flying_h5/dynamic, b: dim_flying/dynamic, direction: greater}
      # The vertical arm's circle: does h close it? (a look taken after its orderings failed)
      - {measure: D0_away, setting: [dim_vertical, dim_vertical_h5], a: nominal, b: static, direction: less}
      - {measure: D0_away, setting: [dim_vertical, dim_vertical_h5], a: static, b: dynamic, direction: less}

  # One knob at a time (docs/robustness.md; its files in docs/robustness/), at the defaults of its time: the plain look and
  # one static base per room. The paper's four orderings in each variant were in git before its first runs (3165a85); the
  # non-inferiority claim and the turning camera's pose claims came later, and are explored.
  robustness:
    description: "The paper's orderings with one knob changed from the defaults of 2026-12-15 (the plain look), 10 paired runs at the paper's size."
    baseline: {experiment: paper, set: {precision: bfloat16, look: plain, texture_detail: 0, shading: phong, static_base: room}}
    runs: 10
    seed: 0
    settings:
      robust_dim_h2: {experiment: robust_dim_h2}
      robust_dim_h4: {experiment: robust_dim_h4}
      robust_dim_h6: {experiment: robust_dim_h6}
      robust_dim_h10: {experiment: robust_dim_h10}
      robust_n_joints_2: {experiment: robust_n_joints_2}
      robust_n_joints_5: {experiment: robust_n_joints_5}
      robust_n_distractors_0: {experiment: robust_n_distractors_0}
      robust_n_distractors_3: {experiment: robust_n_distractors_3}
      robust_camera_yaw_motor: {experiment: robust_camera_yaw_motor}
      robust_camera_yaw_motor_dim_h4: {experiment: robust_camera_yaw_motor_dim_h4}
      robust_camera_yaw_motor_still_base: {experiment: robust_camera_yaw_motor_still_base}
      robust_world_ether: {experiment: robust_world_ether}
      robust_noise_motor_0.05: {experiment: robust_noise_motor_0.05}
      robust_noise_motor_0.2: {experiment: robust_noise_motor_0.2}
      robust_noise_sensor_0.1: {experiment: robust_noise_sensor_0.1}
      robust_noise_sensor_0.5: {experiment: robust_noise_sensor_0.5}
    claims:
      - {measure: D0, setting: all, a: nominal, b: static, direction: less, text: "the paper's orderings"}
      - {measure: D0, setting: all, a: static, b: dynamic, direction: less, text: "the paper's orderings"}
      - {measure: D10, setting: all, a: nominal, b: dynamic, direction: less, text: "the paper's orderings"}
      - {measure: D10, setting: all, a: static, b: dynamic, direction: less, text: "the paper's orderings"}
    explore:
      - {measure: D10, setting: all, a: nominal, b: static, direction: at_most, margin: 1.25}
      - {measure: D0_pose, setting: [robust_camera_yaw_motor, robust_camera_yaw_motor_dim_h4, robust_camera_yaw_motor_still_base], a: nominal, b: static, direction: less}
      - {measure: D0_pose, setting: [robust_camera_yaw_motor, robust_camera_yaw_motor_dim_h4, robust_camera_yaw_motor_still_base], a: static, b: dynamic, direction: less}
      - {measure: D10_pose, setting: [robust_camera_yaw_motor, robust_camera_yaw_motor_dim_h4, robust_camera_yaw_motor_still_base], a: nominal, b: dynamic, direction: less}
      - {measure: D10_pose, setting: [robust_camera_yaw_motor, robust_camera_yaw_motor_dim_h4, robust_camera_yaw_motor_still_base], a: static, b: dynamic, direction: less}
      - {measure: D10_pose, setting: [robust_camera_yaw_motor, robust_camera_yaw_motor_dim_h4, robust_camera_yaw_motor_still_base], a: nominal, b: static, direction: at_most, margin: 1.25}

  # The reference look taken apart (docs/ablation.md; its files in docs/ablation/): each part set back alone, 8 paired runs at
  # the paper's size. The paper's four orderings in each setting were in git before its runs (0d0a173); what each part is
  # worth (a two-sided change against the defaults) is explored.
  ablation:
    description: "The reference look taken apart: each part set back alone, 8 paired runs at the paper's size."
    tables: [changes]
    baseline: {experiment: paper, set: {precision: bfloat16}}
    runs: 8
    seed: 0
    settings:
      defaults: {}
      no_look: {look: plain}
      no_detail: {texture_detail: 0}
      no_shading: {shading: phong}
      static_base_room: {static_base: room}
      before: {look: plain, texture_detail: 0, shading: phong, static_base: room}
    claims:
      - {measure: D0, setting: all, a: nominal, b: static, direction: less, text: "the paper's orderings"}
      - {measure: D0, setting: all, a: static, b: dynamic, direction: less, text: "the paper's orderings"}
      - {measure: D10, setting: all, a: nominal, b: dynamic, direction: less, text: "the paper's orderings"}
      - {measure: D10, setting: all, a: static, b: dynamic, direction: less, text: "the paper's orderings"}
    explore:
      - {measure: D10, setting: all, a: nominal, b: static, direction: at_most, margin: 1.25}
      - {measure: D0, setting: [no_look, no_detail, no_shading, static_base_room, before], a: nominal, b: defaults/nominal, direction: differs}
      - {measure: D0, setting: [no_look, no_detail, no_shading, static_base_room, before], a: static, b: defaults/static, direction: differs}
      - {measure: D0, setting: [no_look, no_detail, no_shading, static_base_room, before], a: dynamic, b: defaults/dynamic, direction: differs}
      - {measure: D10, setting: [no_look, no_detail, no_shading, static_base_room, before], a: nominal, b: defaults/nominal, direction: differs}
      - {measure: D10, setting: [no_look, no_detail, no_shading, static_base_room, before], a: static, b: defaults/static, direction: differs}
      - {measure: D10, setting: [no_look, no_detail, no_shading, static_base_room, before], a: dynamic, b: defaults/dynamic, direction: differs}

  # bfloat16 products against float32 (docs/precision.md; its files in docs/precision/epyc_2026-12-17/): 20 paired runs of
  # quick's sizes. No claim was registered; every comparison is two-sided and explored.
  precision:
    description: "Do D0, D10 or the final loss change when the products run in bfloat16? 20 paired runs of quick's sizes."
    baseline: quick
    runs: 20
    seed: 0
    settings:
      float32: {precision: float32}
      bfloat16: {precision: bfloat16}
    explore:
      - {measure: D0, setting: [bfloat16], a: nominal, b: float32/nominal, direction: differs}
      - {measure: D10, setting: [bfloat16], a: nominal, b: float32/nominal, direction: differs}
      - {measure: D0, setting: [bfloat16], a: static, b: float32/static, direction: differs}
      - {measure: D10, setting: [bfloat16], a: static, b: float32/static, direction: differs}
      - {measure: D0, setting: [bfloat16], a: dynamic, b: float32/dynamic, direction: differs}
      - {measure: D10, setting: [bfloat16], a: dynamic, b: float32/dynamic, direction: differs}
      - {measure: final_loss, setting: [bfloat16], a: nominal, b: float32/nominal, direction: differs}
      - {measure: final_loss, setting: [bfloat16], a: static, b: float32/static, direction: differs}
      - {measure: final_loss, setting: [bfloat16], a: dynamic, b: float32/dynamic, direction: differs}
      - {measure: D0, setting: all, a: nominal, b: static, direction: less}
      - {measure: D0, setting: all, a: static, b: dynamic, direction: less}
      - {measure: D10, setting: all, a: nominal, b: dynamic, direction: less}
      - {measure: D10, setting: all, a: static, b: dynamic, direction: less}
      - {measure: D10, setting: all, a: nominal, b: static, direction: at_most, margin: 1.25}

  # The paper's claim that h is independent of the environment's content (docs/content.md): the same agent, the same motor
  # draws, hops, shuffles and initial weights, in six worlds; nominal mode, 20 paired runs at the paper's size, float32.
  # Registered before its first run (this entry is in git first): for each world, h is as close to the reference look's h
  # as new rooms of the same look make it (the floor), within 1.25 x, and its D0 within 1.25 x the reference look's.
  content_same_h:
    description: "Is h the same in any world? Six worlds, nominal mode, 20 paired runs at the paper's size."
    tables: [changes]
    figure: [D0, D10, hdist_D0@reference, probe_r2]
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 0
    settings:
      reference: {}
      new_rooms: {room_seed: 1}
      plain: {look: plain}
      ether: {world: ether}
      checker: {look: checker}
      replacement: {objects: replacement}
    claims:
      - {measure: hdist_D0@reference, setting: [plain, ether, checker, replacement], a: nominal, b: new_rooms/nominal, direction: at_most, margin: 1.25, text: "h as close to the reference's as the floor"}
      - {measure: D0, setting: [new_rooms, plain, ether, checker, replacement], a: nominal, b: reference/nominal, direction: at_most, margin: 1.25, text: "D0 as low as the reference look's"}
    explore:
      - {measure: hdist_D10@reference, setting: [plain, ether, checker, replacement], a: nominal, b: new_rooms/nominal, direction: at_most, margin: 1.25}
      - {measure: procrustes@reference, setting: [plain, ether, checker, replacement], a: nominal, b: new_rooms/nominal, direction: at_most, margin: 1.25}
      - {measure: D10, setting: [new_rooms, plain, ether, checker, replacement], a: nominal, b: reference/nominal, direction: differs}
      - {measure: probe_r2, setting: [new_rooms, plain, ether, checker, replacement], a: nominal, b: reference/nominal, direction: differs}
      - {measure: id_twonn_h, setting: [new_rooms, plain, ether, checker, replacement], a: nominal, b: reference/nominal, direction: differs}
      - {measure: dim_jac_count, setting: [new_rooms, plain, ether, checker, replacement], a: nominal, b: reference/nominal, direction: differs}

  # The paper's claim that what the agent learns holds throughout its lifetime (docs/content.md): 25 epochs in the
  # reference look, then 25 in another world, Adam and its learning rate started over at the switch in every arm (the
  # control's too, so that the restart's own transient is in the control). Nominal, 20 paired runs at the paper's size,
  # float32. Registered before its first run (this entry is in git first): in each world, D0 at the end, the worst D0 of
  # the five epochs after the switch and the drift of h from the switch to the end are each at most 1.25 x the control's.
  content_lifetime:
    description: "Is h stable over a lifetime? 25 epochs in the reference look, then 25 in another world (Adam restarted at the switch); nominal, 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 0
    tables: [changes]
    figure: [D0, D0_after_switch, drift_D0]
    settings:
      same_rooms: {schedule: [{epochs: 25}, {epochs: 25, restart_lr: true}]}
      new_rooms: {schedule: [{epochs: 25}, {epochs: 25, set: {room_seed: 1}, restart_lr: true}]}
      plain: {schedule: [{epochs: 25}, {epochs: 25, set: {look: plain}, restart_lr: true}]}
      ether: {schedule: [{epochs: 25}, {epochs: 25, set: {world: ether}, restart_lr: true}]}
    claims:
      - {measure: D0, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25, text: "D0 at the end as low as the control's"}
      - {measure: D0_after_switch, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25, text: "the transient no worse than the control's"}
      - {measure: drift_D0, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25, text: "the drift no larger than the control's"}
    explore:
      - {measure: D10, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25}
      - {measure: drift_D10, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25}
      - {measure: drift_procrustes, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.25}
      - {measure: D0_at_switch, setting: [new_rooms, plain, ether], a: nominal, b: same_rooms/nominal, direction: differs}

  # The dimension study's claims 1 and 2 again, on estimators without a threshold, and an arm close to isotropic
  # (docs/dimension.md, "The dimension claims on the new estimators"). Registered before any of its runs (this entry is in
  # git first). Nominal mode (claims 1 and 2 concern nominal's h), 20 paired runs at the paper's size, float32; the Jaco
  # in its three modes. One primary estimator per claim: claim 1 (dim_h 3: h has a third dimension with a 3-D body and not
  # with the planar one) by sv3 / sv2, claim 2 (dim_h 5: h's dimension is higher with a 3-D body) by TwoNN on the motor
  # sample; the other estimators are explored beside them. The Jaco has six motors, the others four: its runs pair with
  # the planar body's by seed and index, not by their motor draws.
  dimension_estimators:
    description: "Does h take the sensor's dimension, by estimators without a threshold? Nominal, 20 paired runs per body at the paper's size; the Jaco (a workspace close to isotropic) in its three modes."
    baseline: {experiment: dim_planar, set: {modes: [nominal]}}
    runs: 20
    seed: 0
    tables: [directions, split, height]
    figure: [sv3_sv2, id_twonn_h, dim_h_count]
    settings:
      planar: {}
      lift: {experiment: dim_lift}
      vertical: {experiment: dim_vertical}
      flying: {experiment: dim_flying}
      jaco: {experiment: dim_jaco, modes: [nominal, static, dynamic]}
      planar_h5: {experiment: dim_planar_h5}
      lift_h5: {experiment: dim_lift_h5}
      vertical_h5: {experiment: dim_vertical_h5}
      flying_h5: {experiment: dim_flying_h5}
      jaco_h5: {experiment: dim_jaco, dim_h: 5}
    claims:
      - {measure: sv3_sv2, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater, text: "claim 1 by sv3 / sv2"}
      - {measure: id_twonn_h, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater, text: "claim 2 by TwoNN"}
      - {measure: D0, setting: jaco, a: nominal, b: static, direction: less, text: "the paper's orderings in the Jaco"}
      - {measure: D0, setting: jaco, a: static, b: dynamic, direction: less, text: "the paper's orderings in the Jaco"}
      - {measure: D10, setting: jaco, a: nominal, b: dynamic, direction: less, text: "the paper's orderings in the Jaco"}
      - {measure: D10, setting: jaco, a: static, b: dynamic, direction: less, text: "the paper's orderings in the Jaco"}
    explore:
      - {measure: id_twonn_h, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater}
      - {measure: id_mle_h, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater}
      - {measure: id_lpca_h, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater}
      - {measure: dim_jac_count, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater}
      - {measure: dim_h_count, setting: [lift, vertical, flying, jaco], a: nominal, b: planar/nominal, direction: greater}
      - {measure: sv3_sv2, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: id_mle_h, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: id_lpca_h, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: dim_jac_count, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: dim_h_count, setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: "dim_h_count@0.05", setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: "dim_h_count@0.2", setting: [lift_h5, vertical_h5, flying_h5, jaco_h5], a: nominal, b: planar_h5/nominal, direction: greater}
      - {measure: D10, setting: jaco, a: nominal, b: static, direction: at_most, margin: 1.25}

  # What makes h spatial (docs/controls.md): the paper's predictor against four controls, each keeping the predictor's
  # data, initial weights, optimiser, epochs and h = encode(m), and changing one thing (mjx_space/objectives.py):
  # untrained (no training: D's chance level for this architecture and motor draw), shuffled (the targets s_t+1 permuted
  # within each room, once per run), motor_autoencoder (h trained to give m back) and no_context (s_t+1 from h_t+1
  # alone). Nominal, 20 paired runs at the paper's size, float32, seed 1 (runs the earlier studies never drew).
  # Registered before its first run (this entry is in git first): the predictor's D0 is lower than each control's and
  # its spatial RSA higher, eight claims in one Holm family. Directional claims: no margin, none to justify.
  controls:
    description: "What makes h spatial? The paper's predictor against four controls that change one thing each (no training, targets shuffled within each room, a motor autoencoder, no current sensation); nominal, 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 1
    figure: [D0, rsa, cka, anisotropy]
    settings:
      untrained: {objective: untrained}
      predict: {}
      shuffled: {objective: shuffled}
      motor_autoencoder: {objective: motor_autoencoder}
      no_context: {objective: no_context}
    claims:
      - {measure: D0, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: greater, text: "the predictor's D0 lower than each control's"}
      - {measure: rsa, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: less, text: "the predictor's spatial RSA higher than each control's"}
    explore:
      - {measure: D10, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: greater}
      - {measure: cka, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: less}
      - {measure: dcor, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: less}
      - {measure: probe_r2, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: less}
      - {measure: anisotropy, setting: [untrained, shuffled, motor_autoencoder, no_context], a: nominal, b: predict/nominal, direction: differs}

  # The fifth control (docs/controls.md): is p already in the pictures? h = g(s), a sensory autoencoder trained to give
  # s back (its encoder 768 -> 200 -> 150 -> 100 -> 3, the predictor's hidden widths; its decoder those reversed),
  # evaluated on the grid's motor states seen in each of the run's 10 rooms from the base at the origin, pooled: one
  # affine fit for all the rooms, the demand the predictor's h, the same in every room, meets. Nominal, the planar
  # body, the paper's size, 20 paired runs, float32, seed 1 (the runs of `controls`: its predict setting is rerun here
  # and must give its numbers bit for bit). Registered before its first run (this entry is in git first), one Holm
  # family of two directional claims; each room's own D0 (its median over the rooms) and the similarity measures are
  # explored.
  controls_sensory:
    description: "Is p already in the pictures? A sensory autoencoder h = g(s), evaluated on the grid's poses seen in each of the run's rooms, pooled, against the paper's predictor; nominal, 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 1
    figure: [D0, rsa, cka, anisotropy]
    settings:
      sensory_autoencoder: {objective: sensory_autoencoder}
      predict: {}
    claims:
      - {measure: D0, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: greater, text: "the predictor's D0 lower than the sensory autoencoder's, pooled over the rooms"}
      - {measure: rsa, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: less, text: "the predictor's spatial RSA higher than the sensory autoencoder's"}
    explore:
      - {measure: D0_room_median, measure_b: D0, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: greater}
      - {measure: D10, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: greater}
      - {measure: cka, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: less}
      - {measure: dcor, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: less}
      - {measure: probe_r2, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: less}
      - {measure: anisotropy, setting: sensory_autoencoder, a: nominal, b: predict/nominal, direction: differs}

  # A world that can refute the claim (docs/controls.md): the sensor senses at W(x), x its position in the room, W a
  # swirl of the room about its centre (warp: 3 radians there, less towards the walls; mjx_space/warp.py), chosen so
  # that D0(W(p), p) on the grid is 0.044, 6.6 x the trained D0 (0.0067): if h encodes the space the agent moves in, it
  # stays affine in p; if it encodes its sensations' geometry, it follows W. The room and the ether, with and without
  # the warp; nominal, 20 paired runs at the paper's size, float32, seed 1. Registered before its first run (this
  # entry is in git first), one Holm family: in each warped world, nominal's D0 of h against p is lower than its D0
  # against W(p), the same runs' two measures paired (the paper's prediction). Static (its base never moves: W(p) and
  # p are then equally good coordinates of what it senses) is explored, as are the warp's costs.
  warp:
    description: "Does h encode space or the sensations' geometry? The world sensed at a swirl W(x) of the sensor's position x; the room and the ether with and without it; nominal (and static where warped), 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 1
    figure: [D0, D0_warp, rsa, anisotropy]
    settings:
      room: {}
      room_warp: {warp: 3.0, modes: [nominal, static]}
      ether: {world: ether}
      ether_warp: {world: ether, warp: 3.0, modes: [nominal, static]}
    claims:
      - {measure: D0, measure_b: D0_warp, setting: [room_warp, ether_warp], a: nominal, b: nominal, direction: less, text: "h affine in p rather than in W(p)"}
    explore:
      - {measure: D0, measure_b: D0_warp, setting: [room_warp, ether_warp], a: static, b: static, direction: differs}
      - {measure: D10, measure_b: D10_warp, setting: [room_warp, ether_warp], a: nominal, b: nominal, direction: less}
      - {measure: D0, setting: room_warp, a: nominal, b: room/nominal, direction: differs}
      - {measure: D0, setting: ether_warp, a: nominal, b: ether/nominal, direction: differs}
      - {measure: rsa, setting: room_warp, a: nominal, b: room/nominal, direction: differs}
      - {measure: rsa, setting: ether_warp, a: nominal, b: ether/nominal, direction: differs}

  # Study A (content_same_h) was the exploration; this is its confirmation on runs it never drew (seed 2), whatever it
  # shows (docs/content.md). Nominal, 20 paired runs at the paper's size, float32. Registered before its first run (this
  # entry is in git first), one Holm family of seven equivalence claims (two one-sided signed-rank tests; the 98%
  # Hodges-Lehmann interval of the paired ratio inside the bounds). Each pair of bounds is [1 / r, r], r = exp(q), q
  # the median over the ordered pairs of unrelated runs (i != j) of |log(x_i / x_j)| in study A (committed before this
  # entry): how far two agents of one world typically differ in that measure. tests/test_content.py recomputes them.
  content_confirm:
    description: "Is h the same in any world? Study A's worlds again, on new runs (seed 2), each claim an equivalence whose bounds are the spread between unrelated runs of study A; nominal, 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 2
    tables: [changes]
    figure: [D0, procrustes@reference, rsa, anisotropy]
    settings:
      reference: {}
      new_rooms: {room_seed: 1}
      plain: {look: plain}
      ether: {world: ether}
      checker: {look: checker}
    claims:
      - {measure: D0, setting: [new_rooms, plain, ether, checker], a: nominal, b: reference/nominal, direction: equivalent, bounds: [0.9495, 1.0532], text: "D0 the same as the reference look's, within the unrelated runs' spread", why: "r = exp(q), q = 0.0519: the median |log(D0_i / D0_j)| over the 380 ordered pairs of unrelated runs of study A's reference setting (docs/content_same_h/reference)"}
      - {measure: procrustes@reference, setting: [plain, ether, checker], a: nominal, b: new_rooms/nominal, direction: equivalent, bounds: [0.6714, 1.4894], text: "h as close to the reference's as the floor (new rooms), within the unrelated runs' spread", why: "r = exp(q), q = 0.3984: the median |log(F_i / F_j)| over the 380 ordered pairs of unrelated runs of study A's floor F (the Procrustes disparity of new_rooms' h to the reference's, docs/content_same_h/new_rooms/pairs.json)"}
    explore:
      - {measure: hdist_D0@reference, setting: [plain, ether, checker], a: nominal, b: new_rooms/nominal, direction: differs}
      - {measure: D10, setting: [new_rooms, plain, ether, checker], a: nominal, b: reference/nominal, direction: differs}
      - {measure: rsa, setting: [new_rooms, plain, ether, checker], a: nominal, b: reference/nominal, direction: differs}
      - {measure: cka, setting: [new_rooms, plain, ether, checker], a: nominal, b: reference/nominal, direction: differs}
      - {measure: anisotropy, setting: [new_rooms, plain, ether, checker], a: nominal, b: reference/nominal, direction: differs}

  # The lifetime study again with Adam continuing through the switch (content_lifetime restarted it in every arm, so
  # that its transient and drift measured relearning; its committed p stay as they are). 25 epochs in the reference
  # look, then 25 in new rooms; the control stays in its rooms. Nominal, 20 paired runs at the paper's size, float32,
  # seed 0 (content_lifetime's runs, so the two designs pair). Registered before its first run (this entry is in git
  # first), its own Holm family of three non-inferiority claims ("no worse", not "the same"). Each margin is r = exp(q),
  # q the median |log(x_i / x_j)| over the ordered pairs of unrelated runs of content_lifetime's control (same_rooms,
  # committed before this entry); tests/test_content.py recomputes them.
  lifetime_continued:
    description: "Is h stable over a lifetime, without restarting Adam? 25 epochs in the reference look, then 25 in new rooms with the optimiser continuing; nominal, 20 paired runs at the paper's size."
    baseline: {experiment: paper, set: {modes: [nominal], precision: float32}}
    runs: 20
    seed: 0
    tables: [changes]
    figure: [D0, D0_after_switch, drift_D0]
    settings:
      same_rooms: {schedule: [{epochs: 25}, {epochs: 25}]}
      new_rooms: {schedule: [{epochs: 25}, {epochs: 25, set: {room_seed: 1}}]}
    claims:
      - {measure: D0, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.0778, text: "D0 at the end no worse than the control's", why: "exp(0.0749): the median |log(D0_i / D0_j)| over unrelated runs of content_lifetime's same_rooms"}
      - {measure: D0_after_switch, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.1120, text: "the transient no worse than the control's", why: "exp(0.1062): the same spread of D0_after_switch"}
      - {measure: drift_D0, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: at_most, margin: 1.1174, text: "the drift no larger than the control's", why: "exp(0.1110): the same spread of drift_D0"}
    explore:
      - {measure: D10, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: differs}
      - {measure: drift_procrustes, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: differs}
      - {measure: D0_at_switch, setting: new_rooms, a: nominal, b: same_rooms/nominal, direction: differs}

  # How much exploration does space take (docs/emergence.md): the total transitions from 1,000 to 100,000, log-spaced,
  # in ten rooms, the three modes, 10 paired runs a cell, float32, seed 3 (runs no study drew). The number of gradient
  # steps is held at the paper's (781 a epoch x 50 = 39,050): each cell's epochs are 39,050 over its steps a epoch
  # (n_rooms x n_transitions // 128), and its checkpoint chunks a tenth of its epochs, so that only the exploration
  # changes. 10,000 transitions in the run's own rooms are held out (n_heldout) in every cell: their loss against the
  # training loss tells exploration from memorisation. Beside the curve: the rooms (1, 3) at the paper's total, and the
  # two smallest amounts at the paper's 50 epochs. Registered before its first run (this entry is in git first), one
  # Holm family of five: D0 falls with exploration in each mode (Page's test along n_transitions), and at the paper's
  # amount nominal's D0 below static's and static's below dynamic's (the method's control). Explored: the held-out
  # loss, D10, and the emergence criterion's rate per cell (python -m mjx_space.emergence).
  emergence_curve:
    description: "How much exploration does space take? D0 against the total transitions (1,000 to 100,000 in ten rooms) with the gradient steps held at the paper's; the three modes, 10 paired runs a cell."
    baseline: {experiment: paper, set: {precision: float32, n_heldout: 1000}}
    runs: 10
    seed: 3
    figure: [D0, heldout_loss, final_loss]
    grid:
      zip:
        n_transitions: [100, 316, 1000, 3162, 10000]
        n_epochs: [5579, 1627, 501, 158, 50]
        chunk_epochs: [558, 163, 50, 16, 5]
    settings:
      rooms_1: {n_rooms: 1, n_transitions: 100000, n_heldout: 10000}
      rooms_3: {n_rooms: 3, n_transitions: 33333, n_heldout: 3333}
      t100_e50: {n_transitions: 100, n_epochs: 50, chunk_epochs: 5}
      t316_e50: {n_transitions: 316, n_epochs: 50, chunk_epochs: 5}
    claims:
      - {measure: D0, trend: n_transitions, a: nominal, direction: decreasing, text: "nominal's D0 falls with exploration"}
      - {measure: D0, trend: n_transitions, a: static, direction: decreasing, text: "static's D0 falls with exploration"}
      - {measure: D0, trend: n_transitions, a: dynamic, direction: decreasing, text: "dynamic's D0 falls with exploration"}
      - {measure: D0, setting: "n_transitions=10000,n_epochs=50,chunk_epochs=5", a: nominal, b: static, direction: less, text: "at the paper's amount, nominal's D0 below static's"}
      - {measure: D0, setting: "n_transitions=10000,n_epochs=50,chunk_epochs=5", a: static, b: dynamic, direction: less, text: "at the paper's amount, static's D0 below dynamic's"}
    explore:
      - {measure: heldout_loss, setting: all, a: nominal, b: nominal, measure_b: final_loss, direction: differs}
      - {measure: D10, trend: n_transitions, a: nominal, direction: decreasing}
      - {measure: D0, setting: [rooms_1, rooms_3], a: nominal, b: "n_transitions=10000,n_epochs=50,chunk_epochs=5/nominal", direction: differs}
      - {measure: D0, setting: t100_e50, a: nominal, b: "n_transitions=100,n_epochs=5579,chunk_epochs=558/nominal", direction: differs}
      - {measure: D0, setting: t316_e50, a: nominal, b: "n_transitions=316,n_epochs=1627,chunk_epochs=163/nominal", direction: differs}

  # Over which hyperparameters does h emerge (docs/emergence.md)? quick's size (ten rooms of 5,000 transitions, 10
  # epochs), nominal, 10 paired runs a cell, float32, seed 4 (runs no study drew), 500 transitions a room held out.
  # 18 cells: dim_h 2, 3, 8 (the space's dimension, the paper's, many more) x the learning rate a tenth of, at and ten
  # times the paper's x the hidden widths at a tenth of the reference's and at them (encoder and predictor zipped).
  # Chosen to reach where emergence fails: an Adam step ten times the paper's, a tenth of its widths, a tenth of its
  # step in 10 epochs. Registered before its first run (this entry is in git first), one Holm family of six: D0 rises
  # with dim_h (Page's test along 2, 3, 8) at each learning rate and width, as it does at the paper's size and
  # hyperparameters (the robustness study: 0.0059, 0.0067, 0.0081, 0.0123 at 2, 3, 4, 10). Reported from the data: each
  # cell's emergence rate by the committed criterion (python -m mjx_space.emergence) with its Wilson interval, the map of
  # rates beside the map of median D0.
  emergence_map:
    description: "Over which hyperparameters does h emerge? dim_h x learning rate x hidden widths at quick's size; nominal, 10 paired runs a cell, each cell's emergence rate."
    baseline: {experiment: quick, set: {modes: [nominal], precision: float32, n_heldout: 500}}
    runs: 10
    seed: 4
    figure: [D0, heldout_loss, id_twonn_h]
    grid:
      cross:
        dim_h: [2, 3, 8]
        lr: [0.0003, 0.003, 0.03]
      zip:
        encoder_hidden: [[15, 10, 5], [150, 100, 50]]
        predictor_hidden: [[20, 15, 10], [200, 150, 100]]
    claims:
      - {measure: D0, trend: dim_h, a: nominal, direction: increasing, text: "D0 rises with dim_h at each learning rate and width"}
    explore:
      - {measure: heldout_loss, setting: all, a: nominal, b: nominal, measure_b: final_loss, direction: differs}
      - {measure: id_twonn_h, trend: dim_h, a: nominal, direction: increasing}

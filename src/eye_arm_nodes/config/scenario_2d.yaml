# Parameters of the 2D scenario: the apprentice RTX imitates a person's arm seen from above.
# Node names are fully qualified as the bringup starts them (namespace/name).
/**:
  ros__parameters:
    scenario: 2d

/apprentice/rtx_driver:
  ros__parameters:
    rate: 100.0                # Hz, physics and joint_states
    watchdog_timeout: 0.5      # s without a valid command before the arm is held
    # safe envelope of normalised (shoulder, elbow) commands; outside it commands are refused
    envelope_low: [0.05, 0.25]
    envelope_high: [0.70, 1.0]

/master/master_arm:
  ros__parameters:
    rate: 100.0                # Hz: the person's ticks (judging rest); its joint_states
    mode: imitate              # imitate | demonstrate | teleop | hold
    appearance: skin           # skin | grey | black | arm2
    imitation_error_std: 4.0   # deg, how far "similar by eye" is from exact
    track_while_moving: true   # track the robot as it moves, misjudging it by one error draw
    settle_tolerance: 0.01     # rad: ready when this close to the imitated posture and still
    settle_speed: 0.05         # rad/s: under this the person's arm is at rest
    settle_time: 0.05          # s at rest before "ready"
    reaction_time: 0.05        # s

/human_overhead/human_overhead:
  ros__parameters:
    camera: human_overhead
    backend: sim               # sim | opencv (device: index or video file)
    rate: 30.0                 # Hz
    appearance: skin

/apprentice_overhead/apprentice_overhead:
  ros__parameters:
    camera: apprentice_overhead
    backend: sim
    rate: 20.0

/eye_arm/eye_arm_neuron:
  ros__parameters:
    eye_rows: 12               # 16x16 blocks of a 192x256 image
    eye_cols: 16
    soft_light_offset: 0.0
    master_image_topic: /human_overhead/image_raw
    own_image_topic: /apprentice_overhead/image_raw

/tinman/tinman:
  ros__parameters:
    model_kind: maxmin_mbms
    train_epochs: 3000
    n_poses: 97                # thesis: 97 image-command pairs, 88 train and 9 test
    n_test: 9
    follow_mode: open_loop     # open_loop | closed_loop
    follow_gain: 0.5
    settle_tolerance: 0.01     # rad
    settle_speed: 0.05         # rad/s
    settle_time: 0.05          # s

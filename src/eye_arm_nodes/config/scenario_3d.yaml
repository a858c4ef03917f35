# Parameters of the 3D scenario: the apprentice RTX imitates a second, identical RTX seen by
# one oblique camera at a person's eye position and (beyond the thesis) a side camera; the
# apprentice is seen by the same two views of its own arm.
/**:
  ros__parameters:
    scenario: 3d

/apprentice/rtx_driver:
  ros__parameters:
    # 50 Hz here (100 in 2D): three cameras and a second RTX already load two cores
    rate: 50.0
    watchdog_timeout: 0.5
    envelope_low: [0.05, 0.25, 0.0]
    envelope_high: [0.95, 1.0, 1.0]

/master/master_arm:
  ros__parameters:
    rate: 50.0
    mode: imitate
    # deg: 0, as in the thesis the second RTX runs the same stored command list (its listing,
    # behaviour 6: "a copy program running on a second robot"), no judgement by eye
    imitation_error_std: 0.0

/master_oblique/master_oblique:
  ros__parameters:
    camera: master_oblique
    backend: sim
    rate: 20.0

# beyond the thesis: a second, fixed camera sees the master's column from the side
/master_side/master_side:
  ros__parameters:
    camera: master_side
    backend: sim
    rate: 20.0

/apprentice_oblique/apprentice_oblique:
  ros__parameters:
    camera: apprentice_oblique
    backend: sim
    rate: 20.0

# the same view of the robot's own arm as master_side's of the master
/apprentice_side/apprentice_side:
  ros__parameters:
    camera: apprentice_side
    backend: sim
    rate: 20.0

/eye_arm/eye_arm_neuron:
  ros__parameters:
    eye_rows: 12
    eye_cols: 16
    master_image_topic: /master_oblique/image_raw
    # its eye is stacked under master_oblique's, and apprentice_side's under
    # apprentice_oblique's: the model reads the robot's own arm as it reads the master
    master_second_image_topic: /master_side/image_raw
    own_image_topic: /apprentice_oblique/image_raw
    own_second_image_topic: /apprentice_side/image_raw

/tinman/tinman:
  ros__parameters:
    model_kind: classic        # the thesis' 3D results came from classic neurons
    train_epochs: 3000
    n_poses: 190               # thesis sec. 6.7: 175 training examples (+ 15 for test)
    n_test: 15
    follow_mode: open_loop

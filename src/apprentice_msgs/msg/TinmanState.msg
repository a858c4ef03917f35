# The state of TINMAN, the apprentice's behaviour state machine.

std_msgs/Header header

# Current behaviour: idle, learn, watch, follow, repeat, test, sleep or wake.
string BEHAVIOUR_IDLE="idle"
string BEHAVIOUR_LEARN="learn"
string BEHAVIOUR_WATCH="watch"
string BEHAVIOUR_FOLLOW="follow"
string BEHAVIOUR_REPEAT="repeat"
string BEHAVIOUR_TEST="test"
string BEHAVIOUR_SLEEP="sleep"
string BEHAVIOUR_WAKE="wake"
string behaviour

# Scenario: 2d (human master, shoulder and elbow neurons) or 3d (second RTX as master,
# shoulder, elbow and z neurons).
string SCENARIO_2D="2d"
string SCENARIO_3D="3d"
string scenario

# Follow mode while following: open_loop (master camera only) or closed_loop (both cameras).
string FOLLOW_MODE_OPEN_LOOP="open_loop"
string FOLLOW_MODE_CLOSED_LOOP="closed_loop"
string follow_mode

# Kind of the eye-arm neuron's active model (its active_model parameter: classic,
# maxmin_alpha, maxmin_alpha_m, maxmin_alpha_0, maxmin_mbms, mbms, maxt_frank, rbf), empty
# before any training.
string model_kind

# Number of sleep-wake cycles lived (incremented by each sleep).
uint32 age

# Training epochs of the trainings TINMAN asked for (after learn or watch), summed over its
# life; trainings called on the neuron directly are not counted.
uint32 epoch

# Examples held in memory.
uint32 n_train
uint32 n_test

# Commands stored in the repeat buffer (what follow recorded).
uint32 n_repeat

# Progress of the current behaviour in [0, 1] (poses done / poses planned, etc.).
float64 progress

# Human-readable status line.
string status

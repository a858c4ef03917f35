# The eye-arm neuron's online learning, published on /eye_arm/learning_progress after every
# training example it learns, after every background refit that lands, and after a clear or
# a load. One row per model kind; the per-joint arrays are row-major, kinds x joints
# (cv_rmse_si[i * len(joints) + j] is kind i, joint j).

std_msgs/Header header

# training examples learned so far (the train set of the neuron's memory)
uint32 n_examples
# folds of the cross-validation (fold f holds examples f, f + k, f + 2k, ...)
uint32 cv_folds
# command names, e.g. shoulder, elbow (, z)
string[] joints
# model kinds learned online: the one-pass fuzzy kinds, then the background-refit ones
string[] model_kinds
# examples the kind's current model (and its cv_rmse) was fitted on
uint32[] n_fitted
# whether n_fitted equals n_examples (one-pass kinds always; a refit kind once its refit of
# the newest data has landed)
bool[] current
# k-fold cross-validated RMSE on the first n_fitted training examples, per kind and joint,
# SI units: rad for shoulder and elbow, m for z; NaN while n_fitted < cv_folds
float64[] cv_rmse_si
# the same in normalised command units (0..1)
float64[] cv_rmse
# the kind whose commands the neuron publishes now ('' before any model exists)
string serving

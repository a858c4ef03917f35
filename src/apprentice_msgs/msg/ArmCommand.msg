# A joint command for an arm in the thesis' normalised units (section 6.1.3).
# This is the output of the eye-arm neurons; drivers convert it to SI joint targets.

std_msgs/Header header

# Shoulder angle, normalised: 0..1 maps 0..180 degrees, 0.5 = upper arm to the side
# (90 degrees from the frontal direction), 0 = front, 1 = back.
float64 shoulder

# Elbow angle between upper arm and forearm, normalised: 0..1 maps 0..180 degrees,
# 1 = fully extended.
float64 elbow

# Column height, normalised over the used stroke of the RTX z axis: 0 = lowest, 1 = highest.
# Only read when use_z is true (3D scenario).
float64 z
bool use_z

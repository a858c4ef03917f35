# The robot's eye: a low-resolution grey image made by averaging 16x16 (or 8x8) blocks of a
# camera image (section 6.1.2). Values are normalised to [0, 1] with 1 = black and 0 = white:
# the arm reads high; a light background reads low, at its grey level (1 - grey / 255, not 0)
# unless the neuron's soft_light_offset parameter removes it.

std_msgs/Header header

# Name of the camera the image came from, e.g. human_overhead.
string camera

# Image size in cells: 12 x 16 or 24 x 32 in the thesis. data has rows * cols values.
uint16 rows
uint16 cols

# Row-major cell values, each in [0, 1].
float32[] data

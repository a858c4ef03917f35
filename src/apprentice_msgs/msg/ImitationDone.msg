# The master says "ready" in the "human imitates the robot" protocol: it has come to rest in
# its imitation of the apprentice's posture (thesis sec. 6.1.4). TINMAN takes the look for a
# pose only with the ready that names that pose, so a late ready for an earlier posture can
# never label an image.

# stamp: when the master said "ready", at rest in its imitation.
std_msgs/Header header

# Since when the master has been at rest in this imitation (at or before header.stamp; zero
# if unknown). An image of the master stamped at or after it shows the copied posture, so a
# look may use it; with a zero still_since the look waits for an image after header.stamp.
builtin_interfaces/Time still_since

# Imitations made by this master since it started (1, 2, ...).
uint32 count

# The apprentice's posture the master copied, as normalised commands in [0, 1]:
# (shoulder, elbow) in 2D, (shoulder, elbow, z) in 3D (thesis sec. 6.1.3).
float64[] copied

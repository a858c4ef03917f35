# One image-command pair for learning eye-arm coordination ("the human imitates the robot":
# the robot posed with command, the eye saw the arm named in arm).

std_msgs/Header header

# The eye image of the imitating (or the robot's own) arm.
EyeImage eye

# The normalised command the robot was holding when the image was taken.
ArmCommand command

# Which arm the image shows: apprentice, human or master.
string ARM_APPRENTICE="apprentice"
string ARM_HUMAN="human"
string ARM_MASTER="master"
string arm

# Which camera took it, e.g. human_overhead, apprentice_overhead, master_oblique.
string camera

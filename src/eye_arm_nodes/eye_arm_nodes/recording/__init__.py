"""Recordings and replay.

rosbag2 bag directories written by the recorder node (``bag``: ``metadata.yaml`` and an MCAP
storage file), MCAP files and their readers (``mcap_io``: a bag or an older single MCAP
file), and a recorded follow read back as TINMAN's repeat buffer (``replay``).
"""

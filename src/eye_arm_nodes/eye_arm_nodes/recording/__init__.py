"""Recordings and replay.

MCAP files written by the recorder node (``mcap_io``), and a recorded follow read back as
TINMAN's repeat buffer (``replay``).
"""

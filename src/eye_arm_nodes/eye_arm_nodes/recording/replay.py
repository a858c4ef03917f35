"""Commands of a recorded follow (a rosbag2 bag or an MCAP file) as TINMAN's repeat buffer."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from eye_arm_nodes.cores.tinman import RepeatBuffer
from eye_arm_nodes.nodes.conversions import command_to_array, stamp_to_seconds

COMMAND_TOPIC = '/apprentice/command'


def repeat_buffer_from_recording(path, n_commands: int, topic: str = COMMAND_TOPIC,
                                 behaviour: str = 'follow') -> RepeatBuffer:
    """Read the commands TINMAN gave while following, from a recording.

    Parameters
    ----------
    path : path
        A rosbag2 bag directory (recorded by the ``recorder`` node, e.g. a main job's
        ``follow``, or by ``ros2 bag record -s mcap``) or a single MCAP file (older
        recordings), holding ``topic`` (apprentice_msgs/ArmCommand) and ``/tinman/state``.
    n_commands : int
        2 (shoulder, elbow) or 3 (with z).
    topic : str
        The command topic.
    behaviour : str
        Only the commands given while TINMAN's state said this behaviour are kept (the
        whole recording when it holds no ``/tinman/state``). Both are placed in time by
        their header stamps (the log time where a stamp is zero), so a command is judged by
        the state in force when it was given, not by the order the recorder received them.

    Returns
    -------
    RepeatBuffer
        Commands with their times (from the header stamps).

    Raises
    ------
    ValueError
        For a missing, unfinished or corrupt bag or file (saying which and why), or a
        recording without such commands.
    """
    from eye_arm_nodes.recording.mcap_io import read_messages
    path = Path(path)
    if not path.is_dir() and path.suffix != '.mcap':
        what = 'it does not exist' if not path.exists() else \
            'neither a directory nor a .mcap file'
        raise ValueError(f'{path} is not an MCAP recording ({what}): a rosbag2 bag '
                         'directory (with metadata.yaml and its .mcap file) or an MCAP file '
                         '(.mcap) is accepted')
    states: list[tuple[float, str]] = []
    commands: list[tuple[float, np.ndarray]] = []
    for name, _, log_time_ns, msg in read_messages(path, [topic, '/tinman/state']):
        if name == topic:
            try:
                commands.append((stamp_to_seconds(msg.header.stamp) or log_time_ns * 1e-9,
                                 command_to_array(msg, use_z=n_commands == 3)))
            except ValueError:
                continue
        else:
            # TINMAN stamps its state when it changes behaviour, before its first command of
            # the new one; the recorder may log the state after that command arrived.
            states.append((stamp_to_seconds(msg.header.stamp) or log_time_ns * 1e-9,
                           msg.behaviour))
    if states:
        states.sort(key=lambda item: item[0])
        times = np.array([t for t, _ in states])
        kept = []
        for t, cmd in commands:
            k = int(np.searchsorted(times, t, side='right')) - 1
            if k >= 0 and states[k][1] == behaviour:
                kept.append((t, cmd))
        commands = kept
    if not commands:
        raise ValueError(f'{path} holds no {topic} commands given during {behaviour}')
    buffer = RepeatBuffer()
    for t, cmd in sorted(commands, key=lambda item: item[0]):
        buffer.append(t, cmd)
    return buffer

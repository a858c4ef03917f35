"""MuJoCo models of the UMI RTX apprentice, a master RTX and a person's arm; cameras; the eye.

ROS-free: the nodes of ``eye_arm_nodes`` wrap this API. Rendering needs an offscreen OpenGL
context: set ``MUJOCO_GL=egl`` (or ``osmesa``) before importing mujoco on a headless machine.
On Linux without a display and with ``MUJOCO_GL`` unset, importing this package sets
``MUJOCO_GL=egl`` (if mujoco was not imported before), as GLFW cannot work there anyway.
"""

import os as _os
import sys as _sys

if (_sys.platform.startswith('linux') and 'MUJOCO_GL' not in _os.environ
        and not _os.environ.get('DISPLAY') and not _os.environ.get('WAYLAND_DISPLAY')):
    _os.environ['MUJOCO_GL'] = 'egl'

from rtx_sim import commands, poses  # noqa: E402
from rtx_sim.eye import Eye, eye  # noqa: E402
from rtx_sim.imitation import HumanImitator  # noqa: E402
from rtx_sim.world import (  # noqa: E402
    APPEARANCES,
    DISTRACTORS,
    LIGHTINGS,
    SCENES,
    SceneOptions,
    World,
)

__all__ = [
    'APPEARANCES',
    'DISTRACTORS',
    'Eye',
    'HumanImitator',
    'LIGHTINGS',
    'SCENES',
    'SceneOptions',
    'World',
    'commands',
    'eye',
    'poses',
]

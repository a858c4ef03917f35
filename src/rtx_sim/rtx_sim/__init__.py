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
from rtx_sim.imitation import HumanImitator, ImitationConfig, ImitationProtocol  # noqa: E402

#: Names of :mod:`rtx_sim.world`, imported on first use: a process that only needs the eye,
#: the commands or the poses (the eye-arm neuron, TINMAN) then starts without loading MuJoCo.
_WORLD_NAMES = ('APPEARANCES', 'DISTRACTORS', 'LIGHTINGS', 'SCENES', 'SceneOptions', 'World')


def __getattr__(name: str):
    """Import the MuJoCo world on first use of one of its names (PEP 562)."""
    if name in _WORLD_NAMES:
        from rtx_sim import world
        return getattr(world, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WORLD_NAMES))

__all__ = [
    'APPEARANCES',
    'DISTRACTORS',
    'Eye',
    'HumanImitator',
    'ImitationConfig',
    'ImitationProtocol',
    'LIGHTINGS',
    'SCENES',
    'SceneOptions',
    'World',
    'commands',
    'eye',
    'poses',
]

"""Shared fixtures: headless rendering through EGL, skipped cleanly where no GL exists."""

import os

# must happen before mujoco is imported anywhere
os.environ.setdefault('MUJOCO_GL', 'egl')

import mujoco  # noqa: E402
import pytest  # noqa: E402

_GL_ERROR = None


def _probe_gl():
    global _GL_ERROR
    try:
        model = mujoco.MjModel.from_xml_string(
            '<mujoco><worldbody><geom size="0.1"/></worldbody></mujoco>')
        renderer = mujoco.Renderer(model, 8, 8)
        renderer.close()
    except Exception as exc:  # noqa: BLE001
        _GL_ERROR = f'{type(exc).__name__}: {exc}'
        return False
    return True


_HAS_GL = _probe_gl()


@pytest.fixture
def needs_gl():
    if not _HAS_GL:
        pytest.skip(f'no OpenGL context (MUJOCO_GL={os.environ.get("MUJOCO_GL")}): {_GL_ERROR}')

"""Camera backends: the simulated camera (MuJoCo, offscreen) and a real one through OpenCV.

Both return grey ``uint8`` frames of one fixed size, so that the eye downstream sees the same
thing whether the arm is simulated or in front of a webcam.
"""
from __future__ import annotations

from dataclasses import dataclass
import logging
from pathlib import Path

import cv2
import numpy as np

_LOG = logging.getLogger(__name__)
BACKENDS = ('sim', 'opencv')


@dataclass
class CameraConfig:
    """What a camera backend needs.

    Attributes
    ----------
    name : str
        Camera name: a camera of the scene (sim) or a label (opencv).
    width, height : int
        Output frame size (pixels); 256 x 192 gives the 12 x 16 eye in 16 x 16 blocks.
    scene, appearance : str
        The rtx_sim scene and the person's appearance (sim).
    distractors, lighting : str
        Scene options (sim).
    noisy_background, antialias : bool
        Scene options (sim).
    device : str
        OpenCV source: a device index (``'0'``) or a video file path (opencv).
    loop : bool
        Start a video file again at its end (opencv).
    """

    name: str
    width: int = 256
    height: int = 192
    scene: str = 'scene_2d'
    appearance: str = 'skin'
    distractors: str = 'none'
    lighting: str = 'normal'
    noisy_background: bool = False
    antialias: bool = False
    device: str = '0'
    loop: bool = True


class SimCamera:
    """Render a named camera of an rtx_sim scene whose arms follow given joint positions."""

    def __init__(self, config: CameraConfig) -> None:
        from rtx_sim import SceneOptions, World
        self.config = config
        self.world = World(config.scene, SceneOptions(
            appearance=config.appearance, distractors=config.distractors,
            lighting=config.lighting, noisy_background=config.noisy_background,
            width=config.width, height=config.height, antialias=config.antialias))
        if config.name not in self.world.camera_names:
            names = ', '.join(self.world.camera_names)
            self.world.close()
            raise ValueError(f'unknown camera {config.name!r} in {config.scene}; '
                             f'accepted: {names}')
        #: the arms' positions as last set, and as the last rendered frame shows them
        self._posed: dict[str, np.ndarray] = {}
        self._shown: dict[str, np.ndarray] = {}
        self._frame: np.ndarray | None = None
        #: frames rendered (the others were the last one again)
        self.renders = 0

    #: A joint that moved less than this (rad, or m for the column) since the last render
    #: leaves the image as it was: a pixel of the scene is about 2 mm, and the arm reaches
    #: 0.5 m, so it would have to move a thousand times as far to change one.
    STILL = 1e-6

    def set_arm(self, arm: str, q: np.ndarray) -> None:
        """Pose an arm of the scene kinematically (from a JointState)."""
        self._posed[arm] = self.world.set_joint_positions(arm, q)

    def read(self) -> np.ndarray:
        """Render one grey frame, or return the last one if the scene has not moved.

        Rendering is deterministic: a scene whose joints all moved by at most
        :attr:`STILL` since the last render would give the same image.
        """
        moved = self._frame is None or any(
            arm not in self._shown or float(np.max(np.abs(q - self._shown[arm]))) > self.STILL
            for arm, q in self._posed.items())
        if moved:
            self._frame = self.world.render(self.config.name)
            self.renders += 1
            self._frame.setflags(write=False)
            self._shown = {arm: q.copy() for arm, q in self._posed.items()}
        return self._frame

    def close(self) -> None:
        """Free the renderer."""
        self.world.close()


class OpenCVCamera:
    """Grab frames from a webcam (device index) or a video file through OpenCV."""

    def __init__(self, config: CameraConfig) -> None:
        self.config = config
        source: int | str
        if config.device.isdigit():
            source = int(config.device)
        else:
            if not Path(config.device).is_file():
                raise ValueError(f'video file {config.device!r} does not exist; give a device '
                                 'index such as 0 or the path of a video file')
            source = config.device
        self.capture = cv2.VideoCapture(source)
        if not self.capture.isOpened():
            raise ValueError(f'OpenCV cannot open {config.device!r} as a camera or video')
        self.frames = 0

    def set_arm(self, arm: str, q: np.ndarray) -> None:
        """A real camera sees real arms: joint states are not used."""

    def read(self) -> np.ndarray | None:
        """Return the next grey frame resized to the configured size, or None at the end."""
        ok, frame = self.capture.read()
        if not ok and self.config.loop and self.frames:
            self.capture.set(cv2.CAP_PROP_POS_FRAMES, 0)
            ok, frame = self.capture.read()
        if not ok or frame is None:
            return None
        self.frames += 1
        grey = frame if frame.ndim == 2 else cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        if grey.shape != (self.config.height, self.config.width):
            grey = cv2.resize(grey, (self.config.width, self.config.height),
                              interpolation=cv2.INTER_AREA)
        return np.ascontiguousarray(grey, dtype=np.uint8)

    def close(self) -> None:
        """Release the device or file."""
        self.capture.release()


def make_camera(backend: str, config: CameraConfig):
    """Build a camera backend by name (``sim`` or ``opencv``)."""
    if backend == 'sim':
        return SimCamera(config)
    if backend == 'opencv':
        return OpenCVCamera(config)
    raise ValueError(f'unknown camera backend {backend!r}; accepted: ' + ', '.join(BACKENDS))

"""Building a scene: the MJCF scene files and their editing into one ``MjSpec``.

What lives here is everything decided before MuJoCo compiles a model: the scene files in
``models/`` (:data:`SCENES`, :func:`scene_path`) and which arms each holds (``_SCENE_ARMS``,
``_JOINTS``); the :class:`SceneOptions` and their tables: the person's arm appearances of
thesis Fig. 6.29 (``_APPEARANCE``), lightings, the noisy background, and the distractor
objects (where they stand: ``_SURFACE_Z``, ``_OUTSIDE_UV``, ``_INSIDE_CMDS``; their bodies:
:func:`add_distractors`). :func:`build_spec` puts the options on a scene file.

The physics of the compiled model and its named queries are in :mod:`rtx_sim.world`; the
cameras and the renderer in :mod:`rtx_sim.render`.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

__all__ = [
    'APPEARANCES',
    'DISTRACTORS',
    'LIGHTINGS',
    'MODELS_DIR',
    'SCENES',
    'SceneOptions',
    'add_distractors',
    'apply_appearance',
    'apply_background',
    'apply_lighting',
    'build_spec',
    'scene_path',
]

MODELS_DIR = Path(__file__).resolve().parent / 'models'
SCENES = ('scene_2d', 'scene_3d')
DISTRACTORS = ('none', 'outside', 'inside')
LIGHTINGS = ('normal', 'dim', 'bright')

#: Arms of each scene: (name, kind); the name is the MJCF prefix and the ROS joint prefix.
_SCENE_ARMS: dict[str, tuple[tuple[str, str], ...]] = {
    'scene_2d': (('apprentice', 'rtx'), ('human', 'human')),
    'scene_3d': (('apprentice', 'rtx'), ('master', 'rtx')),
}
#: Joints of each kind of arm, in the order of the API.
_JOINTS = {
    'rtx': ('zed', 'shoulder', 'elbow', 'yaw', 'gripper'),
    'human': ('shoulder', 'elbow', 'wrist'),
}
#: Surface (z, m) on which distractors stand, per camera that looks down at one; the others
#: (master_side and apprentice_side, horizontal) get none.
_SURFACE_Z = {
    'apprentice_overhead': 0.0,
    'human_overhead': 0.75,
    'master_oblique': 0.0,
    'apprentice_oblique': 0.0,
}

# Appearance of the person's arm (thesis Fig. 6.29). Colours are linear RGB in [0, 1].
_SKIN = (0.70, 0.52, 0.42)
_APPEARANCE: dict[str, dict[str, Any]] = {
    'skin': {'skin': _SKIN, 'sleeve': None, 'sleeve_geoms': (), 'length': 1.0, 'girth': 1.0},
    'grey': {
        'skin': _SKIN, 'sleeve': (0.38, 0.38, 0.39), 'length': 1.0, 'girth': 1.0,
        'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2', 'upper_fold_3',
                         'lower_sleeve', 'lower_fold_1', 'lower_fold_2', 'cuff'),
    },
    'black': {
        'skin': _SKIN, 'sleeve': (0.07, 0.07, 0.08), 'length': 1.0, 'girth': 1.0,
        'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2', 'upper_fold_3',
                         'lower_sleeve', 'lower_fold_1', 'lower_fold_2', 'cuff'),
    },
    # a second person: 10 % longer and 12 % thinner, darker skin, a short navy sleeve
    'arm2': {
        'skin': (0.55, 0.40, 0.32), 'sleeve': (0.16, 0.19, 0.32), 'length': 1.10,
        'girth': 0.88, 'sleeve_geoms': ('upper_sleeve', 'upper_fold_1', 'upper_fold_2'),
    },
}
#: Names of the appearance table, in order.
APPEARANCES = tuple(_APPEARANCE)
_ALL_SLEEVE_GEOMS = _APPEARANCE['grey']['sleeve_geoms']
_LIGHT_SCALE = {'normal': 1.0, 'dim': 0.55, 'bright': 1.45}
# Normalised image positions (u / width, v / height) of distractors outside the arms'
# envelope (image corners), the same for every camera.
_OUTSIDE_UV = ((0.07, 0.10), (0.93, 0.10), (0.95, 0.93))
# Postures (normalised commands) whose hand positions place distractors inside the envelope.
_INSIDE_CMDS = ((0.25, 0.85), (0.55, 0.55), (0.40, 1.0))


def scene_path(scene: str) -> Path:
    """Return the MJCF file of a scene.

    Parameters
    ----------
    scene : str
        One of :data:`SCENES`.

    Returns
    -------
    pathlib.Path
        The scene file inside the installed package.

    Examples
    --------
    >>> scene_path('scene_2d').name
    'scene_2d.xml'
    """
    if scene not in SCENES:
        raise ValueError(f'scene must be one of {SCENES}, got {scene!r}')
    return MODELS_DIR / f'{scene}.xml'


@dataclass(frozen=True)
class SceneOptions:
    """Options of a scene.

    Parameters
    ----------
    appearance : {'skin', 'grey', 'black', 'arm2'}
        The person's arm (thesis Fig. 6.29): bare skin, a grey sleeve, a black sleeve, or a
        second person with other proportions (10 % longer, 12 % thinner, short sleeve). Used
        by scenes with a human arm, validated always.
    distractors : {'none', 'outside', 'inside'}
        Extra objects on the surface under the arm: none, in the image corners outside the
        arm's envelope, or under the arm inside its envelope (sec. 6.6, robustness to
        structured noise).
    lighting : {'normal', 'dim', 'bright'}
        Scale of all lights: 1.0, 0.55 or 1.45.
    noisy_background : bool
        Give the floor and table a blotchy random texture (seeded by ``seed``).
    width, height : int
        Camera image size in pixels (256 x 192 gives the 12 x 16 eye with 16 x 16 blocks).
    seed : int
        Seed of the random parts of the scene (distractor shades, background texture).
    antialias : bool
        Render with 4-sample multisample antialiasing. Off by default: on a CPU renderer it
        costs more than half of a frame's render time, and the eye, which averages blocks
        of pixels, hardly sees it (over the 97 teaching images of the 2D scene its 12 x 16
        values change by 0.0003 on average and 0.035 at most).
    """

    appearance: str = 'skin'
    distractors: str = 'none'
    lighting: str = 'normal'
    noisy_background: bool = False
    width: int = 256
    height: int = 192
    seed: int = 0
    antialias: bool = False

    def __post_init__(self) -> None:
        # the table, not the tuple APPEARANCES, is the one list of appearances: a caller
        # that adds a look to the table for a while (experiments.appearance) can use it
        if self.appearance not in _APPEARANCE:
            raise ValueError(
                f'appearance must be one of {tuple(_APPEARANCE)}, got {self.appearance!r}')
        if self.distractors not in DISTRACTORS:
            raise ValueError(
                f'distractors must be one of {DISTRACTORS}, got {self.distractors!r}')
        if self.lighting not in LIGHTINGS:
            raise ValueError(f'lighting must be one of {LIGHTINGS}, got {self.lighting!r}')
        for name in ('noisy_background', 'antialias'):
            if not isinstance(getattr(self, name), bool):
                raise TypeError(
                    f'{name} must be a bool, got {type(getattr(self, name)).__name__}')
        for name in ('width', 'height', 'seed'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
        for name in ('width', 'height'):
            value = getattr(self, name)
            if not 8 <= value <= 4096:
                raise ValueError(f'{name} must be in [8, 4096] pixels, got {value}')
        if self.seed < 0:
            raise ValueError(f'seed must be >= 0, got {self.seed}')


def build_spec(scene: str, options: SceneOptions) -> mujoco.MjSpec:
    """Load a scene file and put the options on it, all but the distractors.

    Parameters
    ----------
    scene : str
        One of :data:`SCENES`.
    options : SceneOptions
        Appearance (used when the scene has a person's arm), lighting, background, image
        size (the offscreen buffer) and antialiasing.

    Returns
    -------
    mujoco.MjSpec
        The edited spec, not compiled. The distractors are placed from the compiled
        model's cameras and arms (:class:`rtx_sim.world.World`), then added with
        :func:`add_distractors`.

    Examples
    --------
    >>> spec = build_spec('scene_2d', SceneOptions(width=128, height=96))
    >>> spec.visual.global_.offwidth, spec.visual.global_.offheight
    (128, 96)
    """
    path = scene_path(scene)
    if not isinstance(options, SceneOptions):
        raise TypeError(f'options must be a SceneOptions, got {type(options).__name__}')
    spec = mujoco.MjSpec.from_file(str(path))
    if any(kind == 'human' for _, kind in _SCENE_ARMS[scene]):
        apply_appearance(spec, options.appearance)
    apply_lighting(spec, options.lighting)
    if options.noisy_background:
        apply_background(spec, options.seed)
    # the offscreen buffer only ever holds this World's camera images: one of exactly
    # their size renders the same pixels as the scene's larger default buffer for about
    # 30 % less CPU (every frame clears and multisamples the whole buffer)
    spec.visual.global_.offwidth = options.width
    spec.visual.global_.offheight = options.height
    spec.visual.quality.offsamples = 4 if options.antialias else 0
    return spec


def apply_appearance(spec: mujoco.MjSpec, appearance: str) -> None:
    """Dress the person's arm (``human/`` prefix) of a scene spec in one appearance.

    Parameters
    ----------
    spec : mujoco.MjSpec
        A scene with a human arm; edited in place.
    appearance : str
        One of :data:`APPEARANCES`: the colours of skin and sleeve, which sleeve geoms are
        kept (the others are deleted), and the length and girth factors of the arm.
    """
    look = _APPEARANCE[appearance]
    spec.material('human/skin').rgba = [*look['skin'], 1.0]
    if look['sleeve'] is not None:
        spec.material('human/sleeve').rgba = [*look['sleeve'], 1.0]
    for name in _ALL_SLEEVE_GEOMS:
        geom = spec.geom(f'human/{name}')
        if name in look['sleeve_geoms']:
            geom.group = 2
        else:
            spec.delete(geom)
    length, girth = look['length'], look['girth']
    if length == 1.0 and girth == 1.0:
        return
    for body_name in ('forearm', 'hand'):
        body = spec.body(f'human/{body_name}')
        body.pos = [body.pos[0] * length, body.pos[1], body.pos[2]]
    for site_name in ('elbow', 'hand'):
        site = spec.site(f'human/{site_name}')
        site.pos = [site.pos[0] * length, site.pos[1], site.pos[2]]
    human = spec.body('human/shoulder')
    for geom in human.find_all(mujoco.mjtObj.mjOBJ_GEOM):
        if not np.isnan(geom.fromto[0]):
            ft = np.array(geom.fromto, dtype=float)
            ft[[0, 3]] *= length
            geom.fromto = ft
            geom.size = [geom.size[0] * girth, geom.size[1], geom.size[2]]
        elif geom.type == mujoco.mjtGeom.mjGEOM_SPHERE:
            geom.size = [geom.size[0] * girth, 0.0, 0.0]
            geom.pos = [geom.pos[0] * length, geom.pos[1], geom.pos[2]]
        else:
            geom.size = [geom.size[0] * length, geom.size[1] * girth,
                         geom.size[2] * girth]
            geom.pos = [geom.pos[0] * length, geom.pos[1] * girth, geom.pos[2]]

def apply_lighting(spec: mujoco.MjSpec, lighting: str) -> None:
    """Scale the headlight and every light of a scene spec.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The scene; edited in place.
    lighting : str
        One of :data:`LIGHTINGS` (scale 1.0, 0.55 or 1.45).
    """
    scale = _LIGHT_SCALE[lighting]
    if scale == 1.0:
        return
    head = spec.visual.headlight
    head.ambient = np.asarray(head.ambient) * scale
    head.diffuse = np.asarray(head.diffuse) * scale
    for light in spec.lights:
        light.diffuse = np.asarray(light.diffuse) * scale

def apply_background(spec: mujoco.MjSpec, seed: int) -> None:
    """Give the floor and table materials of a scene spec a seeded blotchy texture.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The scene; edited in place (adds the texture ``noisy_background``).
    seed : int
        Seed of the texture.
    """
    rng = np.random.default_rng(seed)
    size = 256
    # periodic blotches (low-pass filtered white noise, so tiles join without seams) plus
    # a fine grain
    white = np.fft.fft2(rng.standard_normal((size, size)))
    freq = np.fft.fftfreq(size)
    lowpass = np.exp(-(freq[:, None] ** 2 + freq[None, :] ** 2) / (2.0 * (5.0 / size) ** 2))
    blotch = np.real(np.fft.ifft2(white * lowpass))
    blotch = (blotch - blotch.min()) / (np.ptp(blotch) + 1e-12)
    grain = rng.random((size, size))
    field = 0.70 + 0.24 * blotch + 0.06 * grain
    rgb = np.repeat(np.clip(field * 255.0, 0, 255).astype(np.uint8)[:, :, None], 3, axis=2)
    tex = spec.add_texture(name='noisy_background', type=mujoco.mjtTexture.mjTEXTURE_2D,
                           width=size, height=size, nchannel=3)
    tex.data = rgb.tobytes()
    for mat in spec.materials:
        if mat.name in ('floor', 'table'):
            mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = 'noisy_background'
            mat.texrepeat = [0.7, 0.7]
            mat.texuniform = True
            mat.rgba = [1.0, 1.0, 1.0, 1.0]


def add_distractors(spec: mujoco.MjSpec, points: Iterable[np.ndarray], seed: int) -> None:
    """Add distractor objects (a cup, a book, a ball, in turn) standing on given points.

    Parameters
    ----------
    spec : mujoco.MjSpec
        The scene; edited in place (bodies ``distractor_<i>``, without collisions).
    points : iterable of numpy.ndarray, shape (3,)
        Points (m, world frame) on the surface on which each object stands.
    seed : int
        Seed of each object's shade of grey and its turn about the vertical.
    """
    rng = np.random.default_rng(seed)
    shapes = ('cup', 'book', 'ball')
    for i, p in enumerate(points):
        shape = shapes[i % len(shapes)]
        grey = float(rng.uniform(0.35, 0.6))
        yaw = float(rng.uniform(0.0, np.pi))
        body = spec.worldbody.add_body(name=f'distractor_{i}',
                                       quat=[np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
        common = {'contype': 0, 'conaffinity': 0, 'rgba': [grey, grey, grey * 0.95, 1.0]}
        if shape == 'cup':
            body.pos = [p[0], p[1], p[2] + 0.045]
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.04, 0.045, 0.0],
                          **common)
        elif shape == 'book':
            body.pos = [p[0], p[1], p[2] + 0.015]
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.07, 0.015],
                          **common)
        else:
            body.pos = [p[0], p[1], p[2] + 0.04]
            body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.04, 0.0, 0.0],
                          **common)

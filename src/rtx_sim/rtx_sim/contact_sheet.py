"""``contact_sheet``: a labelled PNG of every scene, camera, appearance and option, with eyes.

Run ``contact_sheet --out sheet.png``. Every tile shows one camera image (256 x 192 grey) and
beside it the robot's eye of that image (12 x 16 block averages, sec. 6.1.2), enlarged to the
same size and drawn with dark = informative as in the camera image. All arms stand in the
same teaching posture so the tiles compare.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass
import os
from pathlib import Path
import secrets

import cv2
import numpy as np

from rtx_sim.commands import to_joint
from rtx_sim.eye import eye
from rtx_sim.world import APPEARANCES, SceneOptions, World

__all__ = ['Tile', 'compose', 'main', 'render_tiles', 'write_png_atomic']

_LABEL_H = 20
_GAP = 6


@dataclass(frozen=True)
class Tile:
    """One labelled camera image and its eye.

    Parameters
    ----------
    label : str
        Text drawn above the tile.
    image : numpy.ndarray, shape (H, W), dtype uint8
        The grey camera image.
    eye : numpy.ndarray, shape (rows, cols)
        The eye image in [0, 1] (1 = dark).
    """

    label: str
    image: np.ndarray
    eye: np.ndarray


def _pose(world: World, arm: str, cmd: Sequence[float]) -> None:
    q = world.joint_positions(arm)
    names = [n.split('_', 1)[1] for n in world.joint_names(arm)]
    part = to_joint(world.arm_kind(arm), cmd)
    for col, joint in enumerate(('shoulder', 'elbow', 'zed')[: len(cmd)]):
        q[names.index(joint)] = part[col]
    world.set_joint_positions(arm, q)


def _variants() -> list[tuple[str, str, SceneOptions, tuple[str, ...]]]:
    """(scene, label, options, cameras) for every tile row of the sheet."""
    out: list[tuple[str, str, SceneOptions, tuple[str, ...]]] = []
    for look in APPEARANCES:
        cams = ('apprentice_overhead', 'human_overhead') if look == 'skin' else (
            'human_overhead',)
        out.append(('scene_2d', look, SceneOptions(appearance=look), cams))
    extras: list[tuple[str, SceneOptions]] = [
        ('distractors outside', SceneOptions(distractors='outside')),
        ('distractors inside', SceneOptions(distractors='inside')),
        ('lighting dim', SceneOptions(lighting='dim')),
        ('lighting bright', SceneOptions(lighting='bright')),
        ('noisy background', SceneOptions(noisy_background=True)),
    ]
    for label, opts in extras:
        out.append(('scene_2d', label, opts, ('apprentice_overhead', 'human_overhead')))
    # every camera of the 3D scene, the side view of the master (beyond the thesis) included
    out.append(('scene_3d', 'normal', SceneOptions(),
                ('master_oblique', 'master_side', 'apprentice_oblique', 'apprentice_side')))
    for label, opts in extras:
        out.append(('scene_3d', label, opts, ('master_oblique',)))
    return out


def render_tiles(cmd_2d: Sequence[float] = (0.35, 0.7),
                 cmd_3d: Sequence[float] = (0.35, 0.7, 0.5),
                 rows: int = 12, cols: int = 16) -> list[Tile]:
    """Render every scene variant and camera in one posture.

    Parameters
    ----------
    cmd_2d, cmd_3d : sequence of float
        Normalised commands of every arm in 2D (shoulder, elbow) and 3D (+ z).
    rows, cols : int
        Eye size.

    Returns
    -------
    list of Tile
        One tile per (variant, camera).
    """
    tiles = []
    for scene, label, opts, cams in _variants():
        with World(scene, opts) as world:
            for arm in world.arms:
                _pose(world, arm, cmd_2d if scene == 'scene_2d' else cmd_3d)
            for cam in cams:
                img = world.render(cam)
                tiles.append(Tile(f'{scene[-2:]} {cam} | {label}', img, eye(img, rows, cols)))
    return tiles


def compose(tiles: Sequence[Tile], per_row: int = 3) -> np.ndarray:
    """Lay tiles out on a grid with labels.

    Parameters
    ----------
    tiles : sequence of Tile
        Tiles of equal image size.
    per_row : int, optional
        Tiles per row.

    Returns
    -------
    numpy.ndarray, shape (H, W), dtype uint8
        The sheet.
    """
    if not tiles:
        raise ValueError('tiles must not be empty')
    h, w = tiles[0].image.shape
    cell_w = 2 * w + _GAP
    cell_h = h + _LABEL_H
    n_rows = -(-len(tiles) // per_row)
    sheet = np.full((n_rows * (cell_h + _GAP) + _GAP, per_row * (cell_w + _GAP) + _GAP), 255,
                    dtype=np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, per_row)
        y = _GAP + r * (cell_h + _GAP)
        x = _GAP + c * (cell_w + _GAP)
        big = cv2.resize(np.round(255.0 * (1.0 - tile.eye)).astype(np.uint8), (w, h),
                         interpolation=cv2.INTER_NEAREST)
        sheet[y + _LABEL_H:y + cell_h, x:x + w] = tile.image
        sheet[y + _LABEL_H:y + cell_h, x + w + _GAP:x + cell_w] = big
        cv2.putText(sheet, tile.label, (x + 2, y + 14), cv2.FONT_HERSHEY_SIMPLEX, 0.42, 0, 1,
                    cv2.LINE_AA)
        er, ec = tile.eye.shape
        cv2.putText(sheet, f'eye {er}x{ec}', (x + w + _GAP + 4, y + _LABEL_H + 14),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.4, 0, 1, cv2.LINE_AA)
    return sheet


def write_png_atomic(path: Path, image: np.ndarray) -> None:
    """Write a PNG atomically: temporary file in the same folder, fsync, rename.

    The file gets the mode a plain ``open`` gives a new file (0666 less the umask), not the
    0600 of ``tempfile.mkstemp``.

    Parameters
    ----------
    path : pathlib.Path
        Destination.
    image : numpy.ndarray, shape (H, W) or (H, W, 3), dtype uint8
        The picture.
    """
    ok, buf = cv2.imencode('.png', image)
    if not ok:
        raise RuntimeError(f'PNG encoding failed for an image of shape {image.shape}')
    path = Path(path)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, 'O_CLOEXEC', 0)
    for _ in range(100):
        tmp = path.parent / f'.{path.name}.{secrets.token_hex(6)}.tmp'
        try:
            fd = os.open(tmp, flags, 0o666)
            break
        except FileExistsError:
            continue
    else:
        raise FileExistsError(f'no free temporary name for {path.name} in {path.parent}')
    try:
        with os.fdopen(fd, 'wb') as f:
            f.write(buf.tobytes())
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog='contact_sheet',
        description='Write a labelled PNG of every rtx_sim scene, camera, appearance and '
                    'option, each with its eye image enlarged.')
    parser.add_argument('--out', type=Path, required=True, help='PNG file to write')
    parser.add_argument('--shoulder', type=float, default=0.35,
                        help='normalised shoulder command of every arm (default 0.35)')
    parser.add_argument('--elbow', type=float, default=0.7,
                        help='normalised elbow command of every arm (default 0.7)')
    parser.add_argument('--z', type=float, default=0.5,
                        help='normalised column height in 3D (default 0.5)')
    parser.add_argument('--eye', choices=('12x16', '24x32'), default='12x16',
                        help='eye resolution (default 12x16)')
    parser.add_argument('--per-row', type=int, default=3, help='tiles per row (default 3)')
    args = parser.parse_args(argv)
    if args.out.suffix.lower() != '.png':
        parser.error(f'--out must end in .png, got {args.out}')
    if not args.out.parent.is_dir():
        parser.error(f'--out folder does not exist: {args.out.parent}')
    if args.per_row < 1:
        parser.error(f'--per-row must be >= 1, got {args.per_row}')
    rows, cols = (int(x) for x in args.eye.split('x'))
    try:
        tiles = render_tiles((args.shoulder, args.elbow), (args.shoulder, args.elbow, args.z),
                             rows, cols)
    except ValueError as exc:
        parser.error(str(exc))
    sheet = compose(tiles, args.per_row)
    write_png_atomic(args.out, sheet)
    print(f'wrote {args.out} ({len(tiles)} tiles, {sheet.shape[1]} x {sheet.shape[0]} px)')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())

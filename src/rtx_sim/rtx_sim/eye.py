"""The robot's eye: a low-resolution grey image made of block averages (thesis sec. 6.1.2).

A 192 x 256 camera image averaged over 16 x 16 pixel blocks gives the 12 x 16 eye (192
inputs); 8 x 8 blocks give 24 x 32. Grey levels are normalised to [0, 1] with white -> 0 and
black -> 1 (``invert=True``): a dark arm reads high, and a light background low but not 0 -
it reads its own grey level, ``1 - grey / 255`` - unless ``soft_light_offset`` removes it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ['Eye', 'eye']


def _validate_params(rows: int, cols: int, soft_light_offset: float,
                     background_level: float | None = None) -> None:
    for name, value in (('rows', rows), ('cols', cols)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise TypeError(f'{name} must be an int, got {type(value).__name__}')
        if value < 1:
            raise ValueError(f'{name} must be >= 1, got {value}')
    if not 0.0 <= float(soft_light_offset) < 1.0:
        raise ValueError(f'soft_light_offset must be in [0, 1), got {soft_light_offset}')
    if background_level is not None and not 0.0 <= float(background_level) < 1.0:
        raise ValueError(f'background_level must be None or in [0, 1), got {background_level}')


def _validate(image: object, rows: int, cols: int, soft_light_offset: float,
              background_level: float | None = None) -> np.ndarray:
    _validate_params(rows, cols, soft_light_offset, background_level)
    if not isinstance(image, np.ndarray):
        raise TypeError(
            f'image must be a numpy.ndarray of dtype uint8 and shape (H, W), '
            f'got {type(image).__name__}')
    if image.dtype != np.uint8:
        raise ValueError(
            f'image must have dtype uint8 (grey levels 0..255), got dtype {image.dtype}')
    if image.ndim != 2:
        raise ValueError(
            f'image must be a 2-D grey image of shape (H, W), got shape {image.shape}; '
            f'convert colour images to grey first')
    h, w = image.shape
    if h % rows or w % cols:
        raise ValueError(
            f'image shape {image.shape} is not divisible into {rows} x {cols} blocks: H must '
            f'be a multiple of rows and W a multiple of cols (e.g. 192 x 256 for 12 x 16 or '
            f'24 x 32)')
    return image


def eye(
    image: np.ndarray,
    rows: int = 12,
    cols: int = 16,
    soft_light_offset: float = 0.0,
    invert: bool = True,
    background_level: float | None = None,
) -> np.ndarray:
    """Turn a grey camera image into the low-resolution eye image.

    Parameters
    ----------
    image : numpy.ndarray, shape (H, W), dtype uint8
        Grey camera image; H must be a multiple of ``rows`` and W of ``cols``.
    rows, cols : int, optional
        Size of the eye image (12 x 16 or 24 x 32 in the thesis).
    soft_light_offset : float, optional
        Background level to remove, in [0, 1) of the normalised scale (0 = off). After the
        block average ``x`` (normalised, dark -> 1 if ``invert``) the eye is
        ``clip((x - o) / (1 - o), 0, 1)``: everything lighter than the level reads 0 and the
        rest is stretched back to [0, 1].
    invert : bool, optional
        True (default): white -> 0, black -> 1. False: white -> 1, black -> 0.
    background_level : float or None, optional
        Automatic gain (None = off): before the block averages, every grey level is
        multiplied by one gain so that the image's median grey, the background that fills
        most of the view, reads this level in the eye's scale (``1 - grey / 255``), then
        clipped to 0..255. A change of illumination that scales the scene's brightness is
        undone; saturated (white) pixels stay saturated.

    Returns
    -------
    numpy.ndarray, shape (rows, cols), dtype float64
        The eye image in [0, 1].

    Raises
    ------
    TypeError
        If ``image`` is not a numpy array or rows/cols are not integers.
    ValueError
        For a dtype other than uint8, an image that is not 2-D, a size not divisible into
        the blocks, or an offset outside [0, 1).

    Notes
    -----
    Thesis sec. 6.1.2: each input is the average of a block of
    ``(H / rows) x (W / cols)`` neighbouring pixels, normalised to [0, 1] with 256 grey levels
    between white (0) and black (1): ``x = 1 - mean / 255``. The original program (Appendix
    I, ``camera2eye``) added a "soft light" of 50 grey levels to the block mean before
    inverting, with a ceiling of 250: ``x = 1 - min(250, mean + 50) / 255``, which darkens
    nothing but clears a light background to ~0. ``soft_light_offset`` is the same idea in
    normalised units (``50 / 255 ~ 0.196`` there), with a rescale so that black still reads 1.
    ``background_level`` is not in the thesis (which does not say how its camera handled the
    illumination): it stands for a camera's automatic gain control, ``g = (255 (1 - b)) /
    median(image)``, and was added for the lighting test of chapter 6's experiments.

    Examples
    --------
    >>> img = np.full((192, 256), 255, dtype=np.uint8)
    >>> img[:16, :16] = 0
    >>> e = eye(img)
    >>> e.shape, float(e[0, 0]), float(e[0, 1])
    ((12, 16), 1.0, 0.0)
    >>> dim = np.full((192, 256), 100, dtype=np.uint8)
    >>> round(float(eye(dim, background_level=0.2)[0, 0]), 6)
    0.2
    """
    img = _validate(image, rows, cols, soft_light_offset, background_level)
    h, w = img.shape
    pixels = img.astype(np.float64)
    if background_level is not None:
        target = 255.0 * (1.0 - float(background_level))
        pixels = np.clip(pixels * (target / max(float(np.median(pixels)), 1.0)), 0.0, 255.0)
    blocks = pixels.reshape(rows, h // rows, cols, w // cols)
    mean = blocks.mean(axis=(1, 3)) / 255.0
    x = 1.0 - mean if invert else mean
    offset = float(soft_light_offset)
    if offset > 0.0:
        x = np.clip((x - offset) / (1.0 - offset), 0.0, 1.0)
    return x


@dataclass(frozen=True)
class Eye:
    """The eye as a reusable, configured callable; see :func:`eye`.

    Parameters
    ----------
    rows, cols : int
        Size of the eye image.
    soft_light_offset : float
        Background level removed, in [0, 1).
    invert : bool
        White -> 0 and black -> 1 when True.
    background_level : float or None
        Automatic gain: the level the image's median grey is scaled to (None = off).

    Examples
    --------
    >>> Eye(rows=24, cols=32)(np.zeros((192, 256), dtype=np.uint8)).shape
    (24, 32)
    """

    rows: int = 12
    cols: int = 16
    soft_light_offset: float = 0.0
    invert: bool = True
    background_level: float | None = None

    def __post_init__(self) -> None:
        _validate_params(self.rows, self.cols, self.soft_light_offset, self.background_level)

    def __call__(self, image: np.ndarray) -> np.ndarray:
        """Return the eye image of ``image`` (shape (rows, cols), values in [0, 1])."""
        return eye(image, self.rows, self.cols, self.soft_light_offset, self.invert,
                   self.background_level)


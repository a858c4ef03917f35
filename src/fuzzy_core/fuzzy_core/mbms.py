"""MBMS ('Maximize if Bigger, Minimize if Same'): the incremental learner of Fig. 6.18.

Thesis claim (sec. 6.3.3): with four arrays of the size of the input image (weights,
reference, counter, filter) MAX-MIN eye-arm neurons are learned one example at a time;
the counter marks pixels that never changed informatively, and the resulting filter is a
maximal envelope of the arm which, applied to the alpha-composition solution, makes the
model insensitive to objects outside that envelope (sec. 6.3.4).

The thesis gives two versions that differ in two places, offered here as named options:

* which pixels "changed in every example" are reset: Fig. 6.18 says those whose counter
  *equals the number of examples* (``changed_every_example='n_examples'``, the default);
  the MATLAB listing ``mbms`` resets those whose counter equals the *largest counter*,
  ``s(i) == max(s)`` (``'max_counter'``), which also removes the most-changed pixels when
  no pixel changed in every example;
* the read-out: the MATLAB ``mbms`` returns "an MBMS approximate solution for MAX-MIN FRE",
  read out by MAX-MIN composition (``readout='maxmin'``, the default), while the C listing
  ``outmbms`` outputs the *weight of the winning synapse*, the one with the largest
  ``T(x_i, w_i)`` (``readout='winner'``, :func:`winner_readout`).

The defaults follow the text (Fig. 6.18 and "approximate solution for MAX-MIN FRE").
"""

from __future__ import annotations

from dataclasses import dataclass
import logging

import numpy as np

from fuzzy_core._validation import as_unit_array
from fuzzy_core.compositions import maxmin
from fuzzy_core.norms import frank_t

__all__ = ['CHANGED_EVERY_EXAMPLE_RULES', 'MBMS', 'MBMSConfig', 'READOUTS', 'winner_readout']

_LOG = logging.getLogger(__name__)

#: Rules for the pixels "changed in every example": Fig. 6.18 (counter equals the number
#: of examples) or the MATLAB listing (counter equals the largest counter).
CHANGED_EVERY_EXAMPLE_RULES: tuple[str, ...] = ('n_examples', 'max_counter')

#: Read-outs of MBMS weights: MAX-MIN composition, or the listing's ``outmbms`` (the
#: weight of the winning synapse).
READOUTS: tuple[str, ...] = ('maxmin', 'winner')


def winner_readout(X: object, W: object, s: float = 0.0) -> np.ndarray:
    """Read-out of the listing's ``outmbms``: the weight of the winning synapse.

    Parameters
    ----------
    X : array_like, shape (p, m) or (m,)
        Inputs in [0, 1].
    W : array_like, shape (m, n)
        Weights in [0, 1].
    s : float
        Frank parameter of the t-norm that picks the winner (0: MIN, the synapse that
        wins the MAX-MIN composition; the listing calls ``unorm(st, x, w)`` with
        ``st = 1.001``).

    Returns
    -------
    numpy.ndarray, shape (p, n) or (n,)
        ``y_j = w_{i*j}`` with ``i* = argmax_i T_s(x_i, w_ij)``, the first index on ties
        (the listing replaces its best only on a strictly larger value); 0 where every
        ``T_s(x_i, w_ij)`` is 0 (the listing then leaves its output unchanged).

    Raises
    ------
    ValueError
        For inputs outside [0, 1], mismatched shapes or ``s`` outside ``[0, inf]``.

    Notes
    -----
    MAX-MIN outputs ``max_i min(x_i, w_ij)``; the winner read-out outputs the weight alone,
    so it differs from MAX-MIN exactly where the winning input is below its weight.

    Examples
    --------
    >>> winner_readout([0.5, 0.3], [[0.9], [0.2]]).tolist()
    [0.9]
    """
    Xa = as_unit_array(X, 'X')
    single = Xa.ndim == 1
    X2 = Xa[None, :] if single else Xa
    Wa = as_unit_array(W, 'W')
    if X2.ndim != 2 or Wa.ndim != 2 or X2.shape[1] != Wa.shape[0]:
        raise ValueError(f'X must be (p, m) or (m,) and W (m, n) with the same m, got shapes '
                         f'{Xa.shape} and {Wa.shape}')
    T = np.asarray(frank_t(X2[:, :, None], Wa[None, :, :], s))      # (p, m, n)
    win = np.argmax(T, axis=1)                                       # first maximum
    y = Wa[win, np.arange(Wa.shape[1])[None, :]]
    y = np.where(T.max(axis=1) > 0.0, y, 0.0)
    return y[0] if single else y


@dataclass
class MBMSConfig:
    """Configuration of :class:`MBMS`.

    Attributes
    ----------
    threshold : float
        A pixel is *darker* than its reference when it exceeds it by more than this level,
        and the *same* when it is within this level (0.04 in the thesis, sec. 6.3.3).
    min_changes : int
        Pixels whose change counter is below this value are reset (2 in Fig. 6.18).
    changed_every_example : str
        Which pixels count as "changed in every example" and are reset: 'n_examples'
        (Fig. 6.18: counter equals the number of examples, the default) or 'max_counter'
        (the MATLAB listing: counter equals the largest counter, ``s(i) == max(s)``).
    """

    threshold: float = 0.04
    min_changes: int = 2
    changed_every_example: str = 'n_examples'

    def __post_init__(self) -> None:
        """Validate the fields."""
        thr = float(self.threshold)
        if not np.isfinite(thr) or thr < 0.0:
            raise ValueError(f'threshold must be a finite number >= 0, got {self.threshold}')
        if isinstance(self.min_changes, bool) or not isinstance(self.min_changes,
                                                                (int, np.integer)):
            raise TypeError(f'min_changes must be an int, got {type(self.min_changes).__name__}')
        if self.min_changes < 0:
            raise ValueError(f'min_changes must be >= 0, got {self.min_changes}')
        if self.changed_every_example not in CHANGED_EVERY_EXAMPLE_RULES:
            raise ValueError(f'changed_every_example must be one of '
                             f'{list(CHANGED_EVERY_EXAMPLE_RULES)}, got '
                             f'{self.changed_every_example!r}')


class MBMS:
    """Incremental MBMS learner for n MAX-MIN neurons sharing one m-pixel input.

    Parameters
    ----------
    n_inputs : int
        Number of pixels m.
    n_outputs : int
        Number of output neurons n (one weight column each).
    config : MBMSConfig, optional
        Thresholds; defaults to ``MBMSConfig()``.

    Attributes
    ----------
    raw_weights : numpy.ndarray, shape (m, n)
        Weight array before the counter rules.
    reference : numpy.ndarray, shape (m,)
        Darkest level seen so far at each pixel (up to the 'same' tolerance).
    counter : numpy.ndarray of int, shape (m,)
        Number of informative changes seen at each pixel.
    n_examples : int
        Number of examples presented.

    Notes
    -----
    Fig. 6.18, for every example (x, y) and every pixel i:

    * if ``x_i > reference_i + threshold`` (darker): ``reference_i = x_i``,
      ``w_i = y`` and the counter is incremented;
    * elif ``|x_i - reference_i| <= threshold`` (same): ``w_i = min(w_i, y)``;
    * else (lighter): the counter is incremented.

    :meth:`finalize` then resets weight and filter to 0 where the counter is below
    ``min_changes`` or where the pixel "changed in every example" (by the rule of
    ``config.changed_every_example``).  The raw arrays are kept, so learning
    can continue after ``finalize`` (call it again to refresh the filter).

    Examples
    --------
    >>> learner = MBMS(2, 1)
    >>> learner.partial_fit(np.array([0.5, 0.0]), np.array([0.3]))
    >>> learner.partial_fit(np.array([0.0, 0.0]), np.array([0.4]))
    >>> learner.partial_fit(np.array([0.5, 0.0]), np.array([0.2]))
    >>> w, f = learner.finalize()
    >>> w[:, 0].tolist(), f.tolist()
    ([0.2, 0.0], [1.0, 0.0])
    """

    def __init__(self, n_inputs: int, n_outputs: int, config: MBMSConfig | None = None):
        for name, value in (('n_inputs', n_inputs), ('n_outputs', n_outputs)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
                raise TypeError(f'{name} must be an int, got {type(value).__name__}')
            if value < 1:
                raise ValueError(f'{name} must be >= 1, got {value}')
        self.config = MBMSConfig() if config is None else config
        if not isinstance(self.config, MBMSConfig):
            raise TypeError(f'config must be an MBMSConfig, got {type(config).__name__}')
        self.n_inputs = int(n_inputs)
        self.n_outputs = int(n_outputs)
        self.raw_weights = np.zeros((self.n_inputs, self.n_outputs))
        self.reference = np.zeros(self.n_inputs)
        self.counter = np.zeros(self.n_inputs, dtype=np.int64)
        self.n_examples = 0
        self._weights: np.ndarray | None = None
        self._filter: np.ndarray | None = None

    def _check_example(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f'x must have shape ({self.n_inputs},), got {x.shape}')
        if y.shape != (self.n_outputs,):
            raise ValueError(f'y must have shape ({self.n_outputs},), got {y.shape}')
        for name, arr in (('x', x), ('y', y)):
            if not np.all(np.isfinite(arr)) or np.any(arr < 0.0) or np.any(arr > 1.0):
                raise ValueError(f'{name} must contain finite values in [0, 1]')
        return x, y

    def partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        """Present one example (Fig. 6.18, inner loop over all pixels, vectorised).

        Parameters
        ----------
        x : numpy.ndarray, shape (m,)
            Input image, flattened, in [0, 1] (1 = black).
        y : numpy.ndarray, shape (n,)
            Output values of the example, in [0, 1].
        """
        x, y = self._check_example(x, y)
        thr = float(self.config.threshold)
        diff = x - self.reference
        darker = diff > thr
        same = ~darker & (np.abs(diff) <= thr)
        lighter = ~darker & ~same
        self.reference = np.where(darker, x, self.reference)
        self.raw_weights = np.where(darker[:, None], y[None, :], self.raw_weights)
        self.raw_weights = np.where(same[:, None], np.minimum(self.raw_weights, y[None, :]),
                                    self.raw_weights)
        self.counter = self.counter + (darker | lighter)
        self.n_examples += 1
        self._weights = None
        self._filter = None

    def fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Present every row of (X, Y) in order, then :meth:`finalize`.

        Parameters
        ----------
        X : numpy.ndarray, shape (p, m)
            Input images.
        Y : numpy.ndarray, shape (p, n)
            Outputs.

        Returns
        -------
        weights : numpy.ndarray, shape (m, n)
            Final weights.
        filter : numpy.ndarray, shape (m,)
            Final filter (1 keeps a pixel, 0 removes it).
        """
        X = np.asarray(X, dtype=float)
        Y = np.asarray(Y, dtype=float)
        if X.ndim != 2 or Y.ndim != 2 or X.shape[0] != Y.shape[0]:
            raise ValueError(f'X and Y must be 2-D with the same number of rows, got shapes '
                             f'{X.shape} and {Y.shape}')
        for x, y in zip(X, Y, strict=True):
            self.partial_fit(x, y)
        return self.finalize()

    def finalize(self) -> tuple[np.ndarray, np.ndarray]:
        """Apply the counter rules of Fig. 6.18 and return weights and filter.

        Returns
        -------
        weights : numpy.ndarray, shape (m, n)
            Raw weights with the non-informative pixels reset to 0.
        filter : numpy.ndarray, shape (m,)
            1.0 for kept pixels, 0.0 for pixels whose counter is below ``min_changes`` or
            that changed in every example: counter equal to the number of examples
            (Fig. 6.18) or to the largest counter (listing), see :class:`MBMSConfig`.

        Notes
        -----
        Non-destructive: the raw arrays are untouched, so more examples may follow.
        """
        if self.config.changed_every_example == 'max_counter':
            top = int(self.counter.max()) if self.counter.size else 0
        else:
            top = self.n_examples
        drop = (self.counter < self.config.min_changes) | (self.counter == top)
        self._filter = np.where(drop, 0.0, 1.0)
        self._weights = np.where(drop[:, None], 0.0, self.raw_weights)
        _LOG.debug('MBMS finalize: %d of %d pixels kept after %d examples',
                   int(self._filter.sum()), self.n_inputs, self.n_examples)
        return self._weights.copy(), self._filter.copy()

    @property
    def weights(self) -> np.ndarray:
        """Final weights, shape (m, n) (computed by :meth:`finalize` when needed)."""
        if self._weights is None:
            self.finalize()
        assert self._weights is not None
        return self._weights.copy()

    @property
    def filter(self) -> np.ndarray:
        """Final filter, shape (m,) (computed by :meth:`finalize` when needed)."""
        if self._filter is None:
            self.finalize()
        assert self._filter is not None
        return self._filter.copy()

    def predict(self, X: object, readout: str = 'maxmin', s: float = 0.0) -> np.ndarray:
        """Outputs of the final weights for inputs X.

        Parameters
        ----------
        X : array_like, shape (p, m) or (m,)
            Inputs in [0, 1].
        readout : str
            'maxmin' (``max_i min(x_i, w_ij)``, the default) or 'winner' (the weight of the
            winning synapse, the listing's ``outmbms``, :func:`winner_readout`).
        s : float
            'winner' only: Frank parameter of the t-norm that picks the winner (0: MIN).

        Returns
        -------
        numpy.ndarray, shape (p, n) or (n,)
            Outputs.

        Raises
        ------
        ValueError
            For an unknown read-out or bad X.

        Examples
        --------
        >>> learner = MBMS(2, 1)
        >>> learner.partial_fit(np.array([0.5, 0.0]), np.array([0.3]))
        >>> learner.partial_fit(np.array([0.0, 0.0]), np.array([0.4]))
        >>> learner.partial_fit(np.array([0.5, 0.0]), np.array([0.2]))
        >>> learner.predict([0.1, 0.0]).tolist(), learner.predict([0.1, 0.0], 'winner').tolist()
        ([0.1], [0.2])
        """
        if readout not in READOUTS:
            raise ValueError(f'readout must be one of {list(READOUTS)}, got {readout!r}')
        W = self.weights
        if readout == 'winner':
            return winner_readout(X, W, s)
        return maxmin(X, W)

    def to_arrays(self) -> dict[str, np.ndarray]:
        """Raw state as plain arrays (for persistence).

        Returns
        -------
        dict of str to numpy.ndarray
            ``raw_weights``, ``reference``, ``counter``, ``n_examples``, ``threshold``,
            ``min_changes``, ``changed_every_example``.
        """
        return {
            'raw_weights': self.raw_weights.copy(),
            'reference': self.reference.copy(),
            'counter': self.counter.copy(),
            'n_examples': np.array(self.n_examples, dtype=np.int64),
            'threshold': np.array(float(self.config.threshold)),
            'min_changes': np.array(int(self.config.min_changes), dtype=np.int64),
            'changed_every_example': np.array(self.config.changed_every_example),
        }

    @classmethod
    def from_arrays(cls, d: dict[str, np.ndarray]) -> MBMS:
        """Rebuild a learner from :meth:`to_arrays` output.

        Parameters
        ----------
        d : dict of str to numpy.ndarray
            Arrays as written by :meth:`to_arrays`.

        Returns
        -------
        MBMS
            The restored learner.
        """
        missing = [k for k in ('raw_weights', 'reference', 'counter', 'n_examples',
                               'threshold', 'min_changes') if k not in d]
        if missing:
            raise ValueError(f'MBMS arrays are missing {missing}')
        raw = np.asarray(d['raw_weights'], dtype=float)
        if raw.ndim != 2:
            raise ValueError(f'raw_weights must be 2-D, got shape {raw.shape}')
        m, n = raw.shape
        rule = str(np.asarray(d.get('changed_every_example', 'n_examples')))
        cfg = MBMSConfig(threshold=float(d['threshold']), min_changes=int(d['min_changes']),
                         changed_every_example=rule)
        out = cls(m, n, cfg)
        ref = np.asarray(d['reference'], dtype=float)
        cnt = np.asarray(d['counter'], dtype=np.int64)
        if ref.shape != (m,) or cnt.shape != (m,):
            raise ValueError(f'reference and counter must have shape ({m},), got '
                             f'{ref.shape} and {cnt.shape}')
        out.raw_weights = raw.copy()
        out.reference = ref.copy()
        out.counter = cnt.copy()
        out.n_examples = int(d['n_examples'])
        return out

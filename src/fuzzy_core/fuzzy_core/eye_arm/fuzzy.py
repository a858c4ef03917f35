"""The fuzzy eye-arm models: MAX-MIN and MAX-T (Frank) neurons learned by FREs, with COAT.

The thesis' models of secs. 6.3.1-6.3.7 (the kinds of :data:`FUZZY_KINDS`): the shared
machinery (example buffer, COAT band of eq. 6.3, one-pass learning whose cost per example
does not grow with the examples stored while the band stays, see :class:`_FuzzyModel`),
:class:`MaxMinModel` (alpha, alpha_m, alpha_0, alpha with the MBMS filter, raw MBMS; one
registered subclass per kind) and :class:`MaxTFrankModel` (alpha_T, with
an optional gradient refinement). Options :class:`FuzzyOptions`.
"""

from __future__ import annotations

from collections.abc import Callable
import logging
from typing import Any

import numpy as np

from fuzzy_core.compositions import alpha, alpha_T, maxmin, maxt
from fuzzy_core.fre import coat
from fuzzy_core.mbms import MBMS, winner_readout
from fuzzy_core.norms import frank_t, frank_t_grad

from .base import EyeArmModel, _register

__all__ = ['MaxMinModel', 'MaxTFrankModel']

_LOG = logging.getLogger(__name__)


# -- fuzzy models ----------------------------------------------------------------------
class _FuzzyModel(EyeArmModel):
    """Shared machinery of the fuzzy models: example buffer, COAT band, greatest solution.

    One-pass learning (sec. 6.3.3) with a cost per example that does not grow with the
    number p of examples stored, as long as the COAT band does not move:

    * the greatest (alpha / alpha_T) solution is a minimum over examples, so one example
      updates it by an elementwise minimum, O(m n);
    * alpha_m and alpha_0 follow from it (see :class:`MaxMinModel`), with a running
      ``MAX_k Y`` kept in the target scale, O(m n);
    * MBMS (Fig. 6.18) is run on the targets in [0, 1], not on the compressed ones: its
      weights are copies and minima of targets, and compression is increasing and
      affine, so the compressed weights are ``compress`` of the target-scale ones where a
      weight was ever set (reference > 0) and 0 elsewhere, bit for bit what an MBMS fed
      with compressed targets holds, under any band, in O(m n);
    * the band levels ``MAX_k MIN_i X`` and ``MIN_k MAX_i X`` of eq. 6.3 are a running
      maximum and minimum, O(m);
    * the examples are buffered in arrays whose capacity doubles when full (amortised
      O(m + n) per example, never a copy of the whole buffer per example).

    The band moves when an example sets a new record of one of the two levels.  The
    greatest solution is then recomputed from the buffer, O(p m n): an exact update in
    O(1) under a moved band is impossible in general, because for one weight the alpha
    value is ``lo + d MIN{y_k : x_k > lo + d y_k}`` (1 if none; ``d = hi - lo``), a step
    function of the band with up to p steps, one per example, so no summary smaller than
    the examples gives it for every band.  Records are rare: for examples in random order the k-th
    example is a record of either level with probability at most 2 / k, so there are
    O(log p) moves in p examples and the expected total rebuild cost is O(p m n), i.e.
    amortised O(m n) per example.  On the experiments' real data the band moves less
    often still: learning the 88 training pairs of the 2D protocol in teaching order it
    moved 3, 5 and 1 times (seeds 0, 1, 2; about 10 expected in random order) and once
    in the 175 pairs of the 3D protocol (``python bench/bench_fuzzy_online.py``).  With a
    fixed ``band`` option the band never moves and every update is O(m n).  Either way
    any sequence of ``partial_fit`` calls gives exactly the model ``fit`` gives on the
    same examples.

    Attributes
    ----------
    band_moves : int
        Number of ``partial_fit`` calls since the last ``fit`` (or restore) whose example
        moved the COAT band and made the greatest solution be recomputed from the buffer.
    """

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._Xbuf: np.ndarray | None = None    # buffered raw examples, rows [:_p] used
        self._Ybuf: np.ndarray | None = None
        self._p = 0
        self._low = 0.0                          # MAX_k MIN_i X (eq. 6.3)
        self._high = 1.0                         # MIN_k MAX_i X
        self._lo = 0.0
        self._hi = 1.0
        self._ymax: np.ndarray | None = None     # MAX_k Y, target scale, shape (n,)
        self._W_great: np.ndarray | None = None  # greatest solution in the compressed scale
        self._mbms: MBMS | None = None           # MBMS fed with the targets in [0, 1]
        self.band_moves = 0

    def _is_fitted(self) -> bool:
        return self._W_great is not None

    @property
    def _X(self) -> np.ndarray | None:
        """Buffered examples, shape (p, m) (a view of the buffer)."""
        return None if self._Xbuf is None else self._Xbuf[:self._p]

    @property
    def _Y(self) -> np.ndarray | None:
        """Buffered targets, shape (p, n) (a view of the buffer)."""
        return None if self._Ybuf is None else self._Ybuf[:self._p]

    @property
    def n_examples(self) -> int:
        """Number of examples learned (and buffered)."""
        return self._p

    def _set_buffer(self, X: np.ndarray, Y: np.ndarray) -> None:
        cap = max(8, 1 << (len(X) - 1).bit_length())
        self._Xbuf = np.empty((cap, X.shape[1]))
        self._Ybuf = np.empty((cap, Y.shape[1]))
        self._Xbuf[:len(X)] = X
        self._Ybuf[:len(Y)] = Y
        self._p = len(X)

    def _append(self, x: np.ndarray, y: np.ndarray) -> None:
        assert self._Xbuf is not None and self._Ybuf is not None
        if self._p == len(self._Xbuf):              # full: double the capacity
            self._Xbuf = np.concatenate([self._Xbuf, np.empty_like(self._Xbuf)])
            self._Ybuf = np.concatenate([self._Ybuf, np.empty_like(self._Ybuf)])
        self._Xbuf[self._p] = x
        self._Ybuf[self._p] = y
        self._p += 1

    # COAT ----------------------------------------------------------------------------
    def _band_for_levels(self, low: float, high: float) -> tuple[float, float]:
        """Band ``(lo, hi)`` for the levels ``MAX_k MIN_i X`` and ``MIN_k MAX_i X``.

        The fixed ``band`` option if given, else :func:`fuzzy_core.fre.coat` of a one-row
        image whose MIN and MAX are the levels (same formula, same error for an empty
        band as for the whole data set).
        """
        if self.options.band is not None:
            return self.options.band
        return _coat_band(np.array([[low, high]]), np.zeros((1, 1)), self.options.coat_margin)

    def compress(self, Y: np.ndarray) -> np.ndarray:
        """Map targets in [0, 1] into the COAT band ``[lo, hi]`` (eq. 6.3).

        Parameters
        ----------
        Y : numpy.ndarray, shape (p, n) or (n,)
            Targets in [0, 1].

        Returns
        -------
        numpy.ndarray
            ``lo + (hi - lo) * Y``, same shape.
        """
        return self._lo + (self._hi - self._lo) * np.asarray(Y, dtype=float)

    def decompress(self, Yc: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`compress` (not clipped).

        Parameters
        ----------
        Yc : numpy.ndarray
            Values in the compressed scale.

        Returns
        -------
        numpy.ndarray
            ``(Yc - lo) / (hi - lo)``, same shape.
        """
        return (np.asarray(Yc, dtype=float) - self._lo) / (self._hi - self._lo)

    @property
    def band(self) -> tuple[float, float]:
        """Current COAT band ``(lo, hi)``: targets 0 and 1 map to lo and hi."""
        return (self._lo, self._hi)

    # learning --------------------------------------------------------------------------
    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        """Greatest solution for a batch, shape (m, n)."""
        raise NotImplementedError

    def _after_update(self) -> None:
        """Refresh the served weights after every change of the greatest solution."""

    def _mbms_compressed(self) -> MBMS:
        """The MBMS learner in the compressed scale (as if fed with compressed targets)."""
        assert self._mbms is not None
        return _mbms_in_band(self._mbms, self._lo, self._hi)

    def _mbms_weights_compressed(self) -> np.ndarray:
        """Final MBMS weights in the compressed scale, shape (m, n), O(m n)."""
        assert self._mbms is not None
        keep = (self._mbms.filter > 0.0) & (self._mbms.reference > 0.0)
        return np.where(keep[:, None], self.compress(self._mbms.weights), 0.0)

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        low, high = float(X.min(axis=1).max()), float(X.max(axis=1).min())
        band = self._band_for_levels(low, high)   # raises before any state changes
        self._set_buffer(X, Y)
        self._low, self._high = low, high
        self._lo, self._hi = band
        self._ymax = Y.max(axis=0)
        self._mbms = MBMS(X.shape[1], Y.shape[1], self.options.mbms_config())
        for x, y in zip(X, Y, strict=True):
            self._mbms.partial_fit(x, y)
        self._W_great = self._solution(X, self.compress(Y))
        self.band_moves = 0
        self._after_update()
        return 1, []

    def _partial_fit(self, x: np.ndarray, y: np.ndarray) -> None:
        if self._W_great is None:
            self._fit(x[None, :], y[None, :])
            return
        assert self._ymax is not None and self._mbms is not None
        low = max(self._low, float(x.min()))
        high = min(self._high, float(x.max()))
        band = self._band_for_levels(low, high)   # raises before any state changes
        self._append(x, y)
        self._low, self._high = low, high
        self._ymax = np.maximum(self._ymax, y)
        self._mbms.partial_fit(x, y)
        if band != (self._lo, self._hi):
            self._lo, self._hi = band
            self.band_moves += 1
            _LOG.debug('%s: COAT band moved to %s, greatest solution recomputed from %d '
                       'examples', self.kind, band, self._p)
            assert self._X is not None and self._Y is not None
            self._W_great = self._solution(self._X, self.compress(self._Y))
        else:
            term = self._solution(x[None, :], self.compress(y)[None, :])
            self._W_great = np.minimum(self._W_great, term)
        self._after_update()

    # persistence ----------------------------------------------------------------------
    def _state(self) -> dict[str, np.ndarray]:
        assert self._X is not None and self._Y is not None and self._W_great is not None
        state = {'X': self._X.copy(), 'Y': self._Y.copy(),
                 'band': np.array([self._lo, self._hi]), 'W_great': self._W_great.copy()}
        state.update({'mbms_' + k: v for k, v in self._mbms_compressed().to_arrays().items()})
        return state

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        """Restore a state of :meth:`_state` (the arrays of every version so far).

        The running quantities (band levels, ``MAX_k Y``, the target-scale MBMS) are
        recomputed from the buffered examples, once, and checked against the saved band
        and MBMS arrays.
        """
        X = np.asarray(state['X'], dtype=float)
        Y = np.asarray(state['Y'], dtype=float)
        W = np.asarray(state['W_great'], dtype=float)
        band = np.asarray(state['band'], dtype=float)
        m, n = self.n_inputs, self.n_outputs
        if (X.ndim != 2 or X.shape[0] < 1 or X.shape[1] != m
                or Y.shape != (X.shape[0], n) or W.shape != (m, n) or band.shape != (2,)):
            raise ValueError(f'{self.kind} state has inconsistent shapes: X {X.shape}, '
                             f'Y {Y.shape}, W_great {W.shape}, band {band.shape} for '
                             f'n_inputs={m}, n_outputs={n}')
        saved = MBMS.from_arrays({k[len('mbms_'):]: v for k, v in state.items()
                                  if k.startswith('mbms_')})
        if saved.raw_weights.shape != (m, n):
            raise ValueError(f'MBMS state shape {saved.raw_weights.shape} does not match '
                             f'({m}, {n})')
        low, high = float(X.min(axis=1).max()), float(X.max(axis=1).min())
        lo, hi = float(band[0]), float(band[1])
        if not 0.0 <= lo < hi <= 1.0:
            raise ValueError(f'{self.kind} state band must be (lo, hi) with 0 <= lo < hi <= 1, '
                             f'got {band.tolist()}')
        if self.options.band is None:
            expected = self._band_for_levels(low, high)
            if not np.allclose(expected, (lo, hi), rtol=0, atol=1e-12):
                raise ValueError(f'{self.kind} state is inconsistent: band {band.tolist()} is '
                                 f'not the COAT band {list(expected)} of the saved examples')
        mbms = MBMS(m, n, saved.config)
        for x, y in zip(X, Y, strict=True):
            mbms.partial_fit(x, y)
        replay = _mbms_in_band(mbms, lo, hi)
        if (replay.n_examples != saved.n_examples
                or not np.array_equal(replay.counter, saved.counter)
                or not np.allclose(replay.reference, saved.reference, rtol=0, atol=1e-12)
                or not np.allclose(replay.raw_weights, saved.raw_weights, rtol=0,
                                   atol=1e-9)):
            raise ValueError(f'{self.kind} state is inconsistent: the saved MBMS arrays are '
                             f'not those of the saved examples X, Y and band')
        self._set_buffer(X, Y)
        self._low, self._high = low, high
        self._lo, self._hi = lo, hi
        self._ymax = Y.max(axis=0)
        self._mbms = mbms
        self._W_great = W.copy()
        self.band_moves = 0
        self._after_update()


class MaxMinModel(_FuzzyModel):
    """MAX-MIN neurons: alpha, alpha_m, alpha_0, alpha filtered by MBMS, or raw MBMS.

    Notes
    -----
    * ``maxmin_alpha``: greatest solution ``W = X^T alpha Y_c`` (eqs. 2.10, 2.11);
    * ``maxmin_alpha_m``: the 1's of the alpha solution replaced by ``max_k Y_c`` (eq. 6.4);
    * ``maxmin_alpha_0``: the 1's replaced by 0 (sec. 6.3.2; not a general solver);
    * ``maxmin_mbms``: the alpha solution times the MBMS filter (secs. 6.3.3-6.3.4);
    * ``mbms``: the MBMS weights (Fig. 6.18).

    The output is ``Y = decompress(X o W)`` with the MAX-MIN composition (eq. 2.6); for
    ``mbms`` with ``mbms_readout='winner'`` it is the weight of the winning synapse
    instead (the listing's ``outmbms``, :func:`fuzzy_core.mbms.winner_readout`).

    Every kind is served from the incremental state in O(m n) per update, exactly as the
    batch solvers compute it (:func:`fuzzy_core.compositions.alpha_m`,
    :func:`fuzzy_core.compositions.alpha_0`):

    * alpha_m: ``x alpha_m y = MAX_k Y_c if x <= y else y`` differs from ``x alpha y``
      only where alpha gives 1, and ``y <= MAX_k Y_c <= 1``, so
      ``alpha_m = MIN(W_alpha, MAX_k Y_c)`` elementwise, with ``MAX_k Y_c =
      compress(MAX_k Y)`` (compression is increasing) from a running maximum of the
      targets;
    * alpha_0: "the 1's" are the weights where alpha is 1 (``x_ki <= y_kj`` for every
      example: no example constrains the weight), so ``alpha_0 = W_alpha`` with those set
      to 0;
    * maxmin_mbms and mbms: from the target-scale MBMS learner (see
      :class:`_FuzzyModel`).
    """

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._W: np.ndarray | None = None

    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        return alpha(X, Yc)

    def _after_update(self) -> None:
        assert self._W_great is not None and self._mbms is not None
        if self.kind == 'maxmin_alpha':
            self._W = self._W_great
        elif self.kind == 'maxmin_alpha_m':
            assert self._ymax is not None
            self._W = np.minimum(self._W_great, self.compress(self._ymax)[None, :])
        elif self.kind == 'maxmin_alpha_0':
            self._W = np.where(self._W_great >= 1.0, 0.0, self._W_great)
        elif self.kind == 'maxmin_mbms':
            self._W = self._W_great * self._mbms.filter[:, None]
        else:   # 'mbms'
            self._W = self._mbms_weights_compressed()

    @property
    def mbms_filter(self) -> np.ndarray:
        """The MBMS filter, shape (m,) (1 keeps a pixel): the arm's envelope."""
        self._check_fitted()
        assert self._mbms is not None
        return self._mbms.filter

    def _predict(self, X: np.ndarray) -> np.ndarray:
        assert self._W is not None
        if self.kind == 'mbms' and self.options.mbms_readout == 'winner':
            return self.decompress(winner_readout(X, self._W))
        return self.decompress(maxmin(X, self._W))

    def _weights(self) -> np.ndarray:
        assert self._W is not None
        return self._W


@_register
class MaxTFrankModel(_FuzzyModel):
    """MAX-T neurons with the Frank t-norm: greatest solution by alpha_T (sec. 6.3.7).

    Notes
    -----
    ``W = X^T alpha_T Y_c`` (eqs. 2.21, 2.22) is the greatest solution of the MAX-T
    equation ``X o_T W = Y_c`` (eq. 2.19) and is exact whenever the system is solvable.
    Unlike MAX-MIN, the output ``max_i T_s(x_i, w_i)`` varies continuously with the grey
    level of every pixel, so the model interpolates between training commands.

    Default ``s = 10``: sec. 3.3.2 recommends a synaptic parameter of 10 or more for the
    192-input eye-arm neurons, and Appendix F example 4 uses s = 10; between product
    (s = 1) and Lukasiewicz (s -> infinity) it keeps a smooth dependence on grey levels.

    With ``refine_epochs > 0`` the greatest solution is refined by gradient descent on the
    sum of squared errors (subgradient of MAX through the winning synapse, exact
    ``dT/dw`` of the Frank t-norm); a step is kept only if it lowers the error.  The
    refinement is redone by ``fit``; ``partial_fit`` returns to the (incremental) greatest
    solution.

    The alpha_T solution is learned one example at a time as the MAX-MIN one (a running
    minimum, O(m n) per example); a move of the COAT band recomputes it from the buffer,
    which costs more than for MAX-MIN because each term needs the Frank residuum.
    """

    kind = 'maxt_frank'

    def __init__(self, **options: Any) -> None:
        super().__init__(**options)
        self._W_refined: np.ndarray | None = None

    def _solution(self, X: np.ndarray, Yc: np.ndarray) -> np.ndarray:
        return alpha_T(X, Yc, self.options.s)

    def _after_update(self) -> None:
        self._W_refined = None

    def _fit(self, X: np.ndarray, Y: np.ndarray) -> tuple[int, list[float]]:
        super()._fit(X, Y)
        assert self._W_great is not None
        Yc = self.compress(Y)
        history = [self._rmse_c(X, Yc, self._W_great)]
        if self.options.refine_epochs > 0:
            epochs = 1 + self.options.refine_epochs
            on_epoch = None
            if self._progress is not None:
                # epoch 1 is the greatest solution; the refinement's epochs follow it
                W_great = self._W_great
                self._report(1, epochs, lambda: self._rmse_clipped(X, Y, W_great))

                def on_epoch(done: int, W: np.ndarray) -> None:
                    self._report(1 + done, epochs, lambda: self._rmse_clipped(X, Y, W))
            W, hist = _refine_maxt(X, Yc, self._W_great, self.options.s,
                                   self.options.refine_epochs, self.options.refine_lr,
                                   on_epoch)
            self._W_refined = W
            history += [h / (self._hi - self._lo) for h in hist]
        return 1 + self.options.refine_epochs, history

    def _rmse_clipped(self, X: np.ndarray, Y: np.ndarray, W: np.ndarray) -> np.ndarray:
        # what predict gives with weights W: RMSE per output, target scale
        P = np.clip(self.decompress(maxt(X, W, self.options.s)), 0.0, 1.0)
        return np.sqrt(np.mean((P - Y) ** 2, axis=0))

    def _rmse_c(self, X: np.ndarray, Yc: np.ndarray, W: np.ndarray) -> float:
        # same measure as the refinement history: unclipped outputs, target units
        err = maxt(X, W, self.options.s) - Yc
        return float(np.sqrt(np.mean(err ** 2))) / (self._hi - self._lo)

    def _current(self) -> np.ndarray:
        W = self._W_refined if self._W_refined is not None else self._W_great
        assert W is not None
        return W

    def _predict(self, X: np.ndarray) -> np.ndarray:
        return self.decompress(maxt(X, self._current(), self.options.s))

    def _weights(self) -> np.ndarray:
        return self._current()

    def _state(self) -> dict[str, np.ndarray]:
        state = super()._state()
        if self._W_refined is not None:
            state['W_refined'] = self._W_refined
        return state

    def _restore(self, state: dict[str, np.ndarray]) -> None:
        super()._restore(state)
        if 'W_refined' in state:
            W = np.asarray(state['W_refined'], dtype=float)
            if W.shape != (self.n_inputs, self.n_outputs):
                raise ValueError(f'W_refined must have shape ({self.n_inputs}, '
                                 f'{self.n_outputs}), got {W.shape}')
            self._W_refined = W.copy()


def _coat_band(X: np.ndarray, Y: np.ndarray, margin: float) -> tuple[float, float]:
    """COAT band from :func:`fuzzy_core.fre.coat`: where targets 0 and 1 are sent."""
    _, transform = coat(Y, X, margin)
    lo, hi = transform.lo, transform.hi
    return float(lo), float(hi)


def _mbms_in_band(mbms: MBMS, lo: float, hi: float) -> MBMS:
    """Copy of a target-scale MBMS learner as if it had been fed ``lo + (hi - lo) y``.

    MBMS weights are copies and minima of targets (Fig. 6.18) and the compression is
    increasing, so a weight ever set (reference > 0: a darker example set it) is the
    compression of the target-scale weight, bit for bit; weights never set stay 0.
    """
    d = mbms.to_arrays()
    ever_set = mbms.reference > 0.0
    d['raw_weights'] = np.where(ever_set[:, None], lo + (hi - lo) * d['raw_weights'], 0.0)
    return MBMS.from_arrays(d)


def _refine_maxt(X: np.ndarray, Yc: np.ndarray, W0: np.ndarray, s: float, epochs: int,
                 lr: float, on_epoch: Callable[[int, np.ndarray], None] | None = None
                 ) -> tuple[np.ndarray, list[float]]:
    """Gradient descent on SSE of the MAX-T composition, W kept in [0, 1].

    Returns the refined W and the RMSE (compressed scale) after each epoch. ``on_epoch``,
    if given, is called with the epochs done and the kept W after each epoch (an exception
    it raises stops the refinement).
    """
    p, n = Yc.shape
    W = W0.copy()
    cols = np.arange(n)[None, :]

    def forward(Wc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # contributions T_s(x_ki, w_ij), shape (p, m, n)
        Tk = frank_t(X[:, :, None], Wc[None, :, :], s)
        win = np.argmax(Tk, axis=1)                        # (p, n)
        return np.take_along_axis(Tk, win[:, None, :], axis=1)[:, 0, :], win

    Yp, win = forward(W)
    sse = float(np.sum((Yp - Yc) ** 2))
    history = []
    rate = lr
    for _ in range(epochs):
        xw = X[np.arange(p)[:, None], win]                 # winning input, (p, n)
        ww = W[win, cols]                                  # winning weight, (p, n)
        _, dT_dw, _ = frank_t_grad(xw, ww, s)
        g = 2.0 * (Yp - Yc) * dT_dw
        grad = np.zeros_like(W)
        np.add.at(grad, (win, np.broadcast_to(cols, win.shape)), g)
        W_new = np.clip(W - rate * grad, 0.0, 1.0)
        Yp_new, win_new = forward(W_new)
        sse_new = float(np.sum((Yp_new - Yc) ** 2))
        if sse_new < sse:
            W, Yp, win, sse = W_new, Yp_new, win_new, sse_new
            rate *= 1.05
        else:
            rate *= 0.5
        history.append(float(np.sqrt(sse / (p * n))))
        if on_epoch is not None:
            on_epoch(len(history), W)
    return W, history


# one MaxMinModel subclass per MAX-MIN kind, registered for make_model
for _kind in ('maxmin_alpha', 'maxmin_alpha_m', 'maxmin_alpha_0', 'maxmin_mbms', 'mbms'):
    _register(type(f'MaxMinModel_{_kind}', (MaxMinModel,), {'kind': _kind}))

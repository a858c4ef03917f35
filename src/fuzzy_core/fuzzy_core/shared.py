"""Fuzzy neurons with shared weights (FNSW), T* Cartesian product and Boolean synthesis.

Thesis claim (chapter 4): a multi-input fuzzy system ``(X_1 T ... T X_c) o W = Y`` (eq.
4.1) is implemented by one layer of S-T neurons whose synapses each take one element of
every input class and share one weight: ``y = S_j T(T*_{i in E_j} x_i, w_j)`` (eq. 4.4).
Computing the combined input ``T*`` (the pointwise T of all combinations, the fuzzy
Cartesian product) first reduces an FNSW to an ordinary fuzzy neuron, so it learns with
the same gradient equations (sec. 4.2).  Inputs may be excitatory (``x``) or inhibitory
(``1 - x``), and any Boolean function is one FNSW with 0/1 weights built from its
disjunctive normal form (sec. 4.3), e.g. XOR learned in one gradient step.
"""

from __future__ import annotations

from collections.abc import Sequence
import itertools
import logging

import numpy as np

from fuzzy_core.neurons import STHistory, STLayer, STTrainConfig
from fuzzy_core.norms import complement, frank_t

__all__ = [
    'SharedWeightLayer',
    'apply_inhibition',
    'boolean_inputs',
    'boolean_training_set',
    'cartesian_t',
    'dnf_minterms',
    'synthesize_dnf',
]

_LOG = logging.getLogger(__name__)


def _class_arrays(inputs: Sequence[object]) -> list[np.ndarray]:
    if isinstance(inputs, np.ndarray) or not isinstance(inputs, Sequence) or not inputs:
        raise TypeError('inputs must be a non-empty sequence of arrays, one per input class')
    arrays = []
    for c, value in enumerate(inputs):
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 1:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] < 1:
            raise ValueError(f'input class {c} must be a 2-D array (p, m_{c}), got shape '
                             f'{np.shape(value)}')
        if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > 1):
            raise ValueError(f'input class {c} must contain finite values in [0, 1]')
        arrays.append(arr)
    rows = {a.shape[0] for a in arrays}
    if len(rows) != 1:
        raise ValueError(f'every input class must have the same number of rows, got '
                         f'{[a.shape[0] for a in arrays]}')
    return arrays


def cartesian_t(inputs: Sequence[object], s: float = 0.0) -> np.ndarray:
    """T* Cartesian product of several input classes, flattened row by row.

    Parameters
    ----------
    inputs : sequence of array_like
        One array per class, shapes (p, m_1), ..., (p, m_c) (or 1-D for p = 1).
    s : float
        Frank parameter of T (0: MIN).

    Returns
    -------
    numpy.ndarray, shape (p, m_1 * ... * m_c)
        ``z[k, (i_1, ..., i_c)] = T(x1_{k i_1}, ..., xc_{k i_c})`` in C (row-major) order,
        i.e. the 2-D set 'appended row after row' as in Fig. 4.4.

    Notes
    -----
    The ``T*`` of sec. 4.1 (eq. 4.2); for two classes ``z_(i,j) = x_i T v_j``.

    Examples
    --------
    >>> cartesian_t([[0.2, 1.0], [0.5, 0.7]], s=0.0).tolist()
    [[0.2, 0.2, 0.5, 0.7]]
    """
    arrays = _class_arrays(inputs)
    out = arrays[0]
    for arr in arrays[1:]:
        p = out.shape[0]
        out = np.asarray(frank_t(out[:, :, None], arr[:, None, :], s)).reshape(p, -1)
    return out


def apply_inhibition(x: object, inhibitory: object) -> np.ndarray:
    """Complement the inhibitory inputs (``1 - x``), keep the excitatory ones.

    Parameters
    ----------
    x : array_like, shape (..., m)
        Inputs in [0, 1].
    inhibitory : array_like of bool, shape (m,)
        True where the input is inhibitory.

    Returns
    -------
    numpy.ndarray
        Same shape as ``x``.

    Notes
    -----
    Sec. 4.2, 'Excitatory and inhibitory inputs'.

    Examples
    --------
    >>> apply_inhibition([0.2, 0.9], [False, True]).round(6).tolist()
    [0.2, 0.1]
    """
    xa = np.asarray(x, dtype=float)
    mask = np.asarray(inhibitory)
    if mask.dtype != bool:
        raise TypeError(f'inhibitory must be an array of bool, got dtype {mask.dtype}')
    if mask.shape != xa.shape[-1:]:
        raise ValueError(f'inhibitory must have shape {xa.shape[-1:]}, got {mask.shape}')
    return np.where(mask, np.asarray(complement(xa)), xa)


class SharedWeightLayer:
    """A layer of n S-T fuzzy neurons with shared weights over c input classes.

    Parameters
    ----------
    class_sizes : sequence of int
        Sizes m_1, ..., m_c of the input classes.
    n_outputs : int
        Number of neurons n.
    s_T, s_S : float
        Frank parameters (the T* product uses ``s_T`` as well).
    inhibitory : sequence of array_like of bool, optional
        Per class, which inputs are inhibitory (complemented before T*).
    weights : array_like, shape (m_1 * ... * m_c, n), optional
        Initial shared weights.
    seed : int
        Seed of the random initial weights.

    Notes
    -----
    Eq. (4.4): ``y_k = S_j T(T*(x), w_jk)``, using ``T(T(x_i, v_j), w_ij) = T(x_i, v_j,
    w_ij)``; learning uses the gradient equations of the fundamental fuzzy neuron on the
    combined input (sec. 4.2).

    Examples
    --------
    >>> layer = SharedWeightLayer([2, 2], 1, s_T=1e-9, s_S=1e-9,
    ...                           weights=[[0.0], [1.0], [1.0], [0.0]])
    >>> layer.forward([[0.0, 1.0], [1.0, 0.0]]).round(3).tolist()
    [[1.0]]
    """

    def __init__(self, class_sizes: Sequence[int], n_outputs: int, s_T: float = 0.1,
                 s_S: float = 0.1, inhibitory: Sequence[object] | None = None,
                 weights: object | None = None, seed: int = 0) -> None:
        sizes = list(class_sizes)
        if not sizes or any(isinstance(v, bool) or not isinstance(v, (int, np.integer))
                            or v < 1 for v in sizes):
            raise ValueError(f'class_sizes must be a non-empty list of ints >= 1, got '
                             f'{class_sizes}')
        self.class_sizes = [int(v) for v in sizes]
        self.inhibitory = None
        if inhibitory is not None:
            masks = [np.asarray(mk) for mk in inhibitory]
            if len(masks) != len(sizes) or any(mk.shape != (m,) or mk.dtype != bool
                                               for mk, m in zip(masks, sizes, strict=True)):
                raise ValueError('inhibitory must give one bool array of shape (m_c,) per '
                                 'input class')
            self.inhibitory = masks
        self.core = STLayer(int(np.prod(sizes)), n_outputs, s_T=s_T, s_S=s_S,
                            weights=weights, seed=seed)

    @property
    def weights(self) -> np.ndarray:
        """Shared weights, shape (m_1 * ... * m_c, n)."""
        return self.core.weights

    def weight_slices(self) -> np.ndarray:
        """Weights reshaped to (m_1, ..., m_c, n): the 'slices' of Fig. 4.5."""
        return self.core.weights.reshape(*self.class_sizes, self.core.n_outputs)

    def combine(self, inputs: Sequence[object]) -> np.ndarray:
        """Compute the combined input T*, after complementing the inhibitory inputs.

        Parameters
        ----------
        inputs : sequence of array_like
            One (p, m_c) array per class.

        Returns
        -------
        numpy.ndarray, shape (p, m_1 * ... * m_c)
            The combined inputs.
        """
        arrays = _class_arrays(inputs)
        if [a.shape[1] for a in arrays] != self.class_sizes:
            raise ValueError(f'input class sizes must be {self.class_sizes}, got '
                             f'{[a.shape[1] for a in arrays]}')
        if self.inhibitory is not None:
            arrays = [apply_inhibition(a, mk) for a, mk in zip(arrays, self.inhibitory,
                                                               strict=True)]
        return cartesian_t(arrays, self.core.s_T)

    def forward(self, inputs: Sequence[object]) -> np.ndarray:
        """Compute the outputs of eq. (4.4).

        Parameters
        ----------
        inputs : sequence of array_like
            One (p, m_c) array per class.

        Returns
        -------
        numpy.ndarray, shape (p, n)
            Neuron outputs.
        """
        return self.core.forward(self.combine(inputs))

    def fit(self, inputs: Sequence[object], B: object, config: STTrainConfig | None = None
            ) -> STHistory:
        """Gradient descent on the shared weights (and optionally s), sec. 4.2.

        Parameters
        ----------
        inputs : sequence of array_like
            One (p, m_c) array per class.
        B : array_like, shape (p, n)
            Targets.
        config : STTrainConfig, optional
            Training settings.

        Returns
        -------
        STHistory
            Per-epoch SSE and parameters.
        """
        return self.core.fit(self.combine(inputs), np.asarray(B, dtype=float), config)


def boolean_inputs(x: object) -> list[np.ndarray]:
    """Input classes ``{not x_i, x_i}`` of n Boolean (or fuzzy) variables.

    Parameters
    ----------
    x : array_like, shape (p, n_vars)
        Variable values in [0, 1].

    Returns
    -------
    list of numpy.ndarray
        n_vars arrays of shape (p, 2): ``[1 - x_i, x_i]``.

    Examples
    --------
    >>> [a.tolist() for a in boolean_inputs([[1.0, 0.0]])]
    [[[0.0, 1.0]], [[1.0, 0.0]]]
    """
    xa = np.atleast_2d(np.asarray(x, dtype=float))
    if xa.ndim != 2:
        raise ValueError(f'x must be a 2-D array (p, n_vars), got shape {xa.shape}')
    if not np.all(np.isfinite(xa)) or np.any(xa < 0) or np.any(xa > 1):
        raise ValueError('x must contain finite values in [0, 1]')
    return [np.column_stack([np.asarray(complement(xa[:, i])), xa[:, i]])
            for i in range(xa.shape[1])]


def dnf_minterms(terms: Sequence[Sequence[int | None]], n_vars: int) -> np.ndarray:
    """Minterm indicator of a DNF: which of the 2**n_vars input combinations are TRUE.

    Parameters
    ----------
    terms : sequence of sequence of {0, 1, None}
        Each term gives, per variable, 1 (``x_i``), 0 (``not x_i``) or None (absent).
    n_vars : int
        Number of variables.

    Returns
    -------
    numpy.ndarray, shape (2**n_vars,)
        1.0 for every minterm covered by a term, in the order of :func:`cartesian_t` over
        :func:`boolean_inputs` (binary number ``x_1 x_2 ... x_n``).

    Examples
    --------
    >>> dnf_minterms([(1, 0), (0, 1)], 2).tolist()      # XOR
    [0.0, 1.0, 1.0, 0.0]
    """
    if isinstance(n_vars, bool) or not isinstance(n_vars, (int, np.integer)) or n_vars < 1:
        raise ValueError(f'n_vars must be an int >= 1, got {n_vars}')
    table = np.zeros(2 ** n_vars)
    for t, term in enumerate(terms):
        lits = list(term)
        if len(lits) != n_vars or any(v not in (0, 1, None) for v in lits):
            raise ValueError(f'term {t} must have {n_vars} entries in {{0, 1, None}}, got '
                             f'{term}')
        choices = [(0, 1) if v is None else (v,) for v in lits]
        for bits in itertools.product(*choices):
            table[int(''.join(str(b) for b in bits), 2)] = 1.0
    return table


def synthesize_dnf(terms: Sequence[Sequence[int | None]], n_vars: int, s: float = 0.01
                   ) -> SharedWeightLayer:
    """One FNSW computing the Boolean function given by a DNF (sec. 4.3 proposition).

    Parameters
    ----------
    terms : sequence of sequence of {0, 1, None}
        The DNF (see :func:`dnf_minterms`).
    n_vars : int
        Number of variables.
    s : float
        Frank parameter of S and T (any logic works on Boolean inputs).

    Returns
    -------
    SharedWeightLayer
        Classes ``{not x_i, x_i}``, weights 1 on the TRUE minterms and 0 elsewhere.

    Examples
    --------
    >>> xor = synthesize_dnf([(1, 0), (0, 1)], 2)
    >>> xor.forward(boolean_inputs([[0, 0], [0, 1], [1, 0], [1, 1]])).round(9).ravel().tolist()
    [0.0, 1.0, 1.0, 0.0]
    """
    w = dnf_minterms(terms, n_vars)[:, None]
    return SharedWeightLayer([2] * n_vars, 1, s_T=s, s_S=s, weights=w)


def boolean_training_set(truth: object) -> tuple[np.ndarray, np.ndarray]:
    """Training set of Table 4.4: T*-preprocessed Boolean inputs and the truth table.

    Parameters
    ----------
    truth : array_like, shape (2**n_vars,)
        Output for each input combination in binary order.

    Returns
    -------
    Z : numpy.ndarray, shape (2**n_vars, 2**n_vars)
        Combined inputs (an identity matrix for crisp inputs).
    y : numpy.ndarray, shape (2**n_vars, 1)
        Targets.
    """
    t = np.asarray(truth, dtype=float).ravel()
    n_vars = int(round(np.log2(t.size))) if t.size else 0
    if t.size < 2 or 2 ** n_vars != t.size:
        raise ValueError(f'truth must have 2**n_vars entries, got {t.size}')
    X = np.array(list(itertools.product((0.0, 1.0), repeat=n_vars)))
    return cartesian_t(boolean_inputs(X), 0.0), t[:, None]

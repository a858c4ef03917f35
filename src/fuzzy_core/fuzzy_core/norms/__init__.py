"""Triangular norms and conorms: the Frank (fundamental) family and Table 3.1 of the thesis.

Every public name is exported here (``from fuzzy_core.norms import frank_t``); each concern
lives in its own module:

* :mod:`~fuzzy_core.norms.frank` -- the Frank t-norm and t-conorm, binary and n-ary
  (eqs. 3.6, 3.7, 2.16, 2.17, 3.9), the standard complement (eq. 2.30) and the Frank
  residuum (eq. 2.21): ``frank_t``, ``frank_s``, ``frank_t_reduce``, ``frank_s_reduce``,
  ``complement``, ``frank_residuum``.
* :mod:`~fuzzy_core.norms.frank_grad` -- their derivatives for the learning equations
  (eqs. 3.19-3.21): ``frank_t_grad``, ``frank_s_grad``, ``frank_t_reduce_grad``,
  ``frank_s_reduce_grad``.
* :mod:`~fuzzy_core.norms.families` -- the twelve pairs of Table 3.1 and the residuum of
  any of their t-norms: ``TNormPair``, ``NORMS``, ``get_pair``, ``residuum``.
* :mod:`~fuzzy_core.norms._kernels` (private) -- what those modules share: the Frank
  kernels on validated arrays, the log domain they compute in (its notes are there), the
  residuum kernel, the argument checks and the float-or-array output.
"""

from .families import NORMS, TNormPair, get_pair, residuum
from .frank import (
    complement,
    frank_residuum,
    frank_s,
    frank_s_reduce,
    frank_t,
    frank_t_reduce,
)
from .frank_grad import (
    frank_s_grad,
    frank_s_reduce_grad,
    frank_t_grad,
    frank_t_reduce_grad,
)

__all__ = [
    'frank_t',
    'frank_s',
    'frank_t_reduce',
    'frank_s_reduce',
    'frank_residuum',
    'frank_t_grad',
    'frank_s_grad',
    'frank_t_reduce_grad',
    'frank_s_reduce_grad',
    'complement',
    'TNormPair',
    'NORMS',
    'get_pair',
    'residuum',
]

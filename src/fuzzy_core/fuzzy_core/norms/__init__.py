"""Triangular norms and conorms: the Frank (fundamental) family and Table 3.1 of the thesis.

The module ``fuzzy_core/norms.py`` became this package; its whole content is, for this one
step, :mod:`fuzzy_core.norms.families`, and the next step splits it along its seams.
Every public name is exported here as before.
"""

from .families import (
    NORMS,
    TNormPair,
    complement,
    frank_residuum,
    frank_s,
    frank_s_grad,
    frank_s_reduce,
    frank_s_reduce_grad,
    frank_t,
    frank_t_grad,
    frank_t_reduce,
    frank_t_reduce_grad,
    get_pair,
    residuum,
)

# private kernels that fuzzy_core.compositions and the tests use
from .families import _finish as _finish
from .families import _frank_residuum_kernel as _frank_residuum_kernel
from .families import _lnabsexpm1 as _lnabsexpm1
from .families import _lnabsexpm1_scalar as _lnabsexpm1_scalar
from .families import _numeric_residuum as _numeric_residuum
from .families import _s_exact as _s_exact
from .families import _t_exact as _t_exact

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

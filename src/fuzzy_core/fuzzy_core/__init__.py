"""fuzzy_core: fuzzy neural theory of the robot apprentice thesis (A. Stoica, 1996) in numpy.

Submodules: ``norms`` (t-norms, Table 3.1, Frank family), ``compositions`` (MAX-MIN, S-T,
alpha-compositions), ``fre`` (fuzzy relational equations), ``reproduce`` (thesis
reproductions). Import them explicitly, e.g. ``from fuzzy_core import norms``.
"""

__version__ = '0.1.0'

__all__ = ['norms', 'compositions', 'fre', 'reproduce']

"""The one check of a system's examples, shared by the compositions and the FRE solvers."""

import numpy as np
import pytest

from fuzzy_core._validation import check_examples
from fuzzy_core.compositions import alpha, alpha_0, alpha_m, alpha_T
from fuzzy_core.fre import check_solvable, greatest_solution, minimal_solutions

# every public function that validates examples (X, Y) first, each called as f(X, Y)
USERS = [alpha, alpha_m, alpha_0, lambda X, Y: alpha_T(X, Y, 2.0), greatest_solution,
         check_solvable, minimal_solutions]


def test_shapes_of_vectors():
    X, Y = check_examples([[0.2, 0.9], [0.5, 0.1]], [0.3, 0.4])
    assert X.shape == (2, 2) and Y.shape == (2, 1)      # one output per example
    X, Y = check_examples([0.2, 0.9], [0.3, 0.4])
    assert X.shape == (1, 2) and Y.shape == (1, 2)      # one example with two outputs
    X, Y = check_examples([[0.2, 0.9]], [0.3])
    assert X.shape == (1, 2) and Y.shape == (1, 1)
    assert X.dtype == np.float64 and Y.tolist() == [[0.3]]


@pytest.mark.parametrize('f', USERS)
def test_every_user_gives_the_same_errors(f):
    with pytest.raises(ValueError, match=r'^X and Y must have the same number of rows '
                                         r'\(examples\), got 2 and 3$'):
        f(np.zeros((2, 2)), np.zeros((3, 1)))
    with pytest.raises(ValueError, match=r'^Y must be 1-D or 2-D, got 3-D array of shape '
                                         r'\(1, 1, 1\)$'):
        f(np.zeros((1, 2)), np.zeros((1, 1, 1)))
    with pytest.raises(ValueError, match=r'^X must not be empty, got shape \(0, 2\)$'):
        f(np.zeros((0, 2)), np.zeros((0, 1)))
    with pytest.raises(ValueError, match=r'^Y must be in \[0, 1\], got 1\.5 at index \(1,\)$'):
        f(np.zeros((2, 2)), [0.5, 1.5])

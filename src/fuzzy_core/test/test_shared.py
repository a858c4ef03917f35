"""Tests of fuzzy neurons with shared weights, T*, inhibition and Boolean synthesis."""

import itertools

import numpy as np
import pytest

from fuzzy_core.neurons import STTrainConfig
from fuzzy_core.shared import (
    SharedWeightLayer,
    apply_inhibition,
    boolean_inputs,
    boolean_training_set,
    cartesian_t,
    dnf_minterms,
    synthesize_dnf,
)

CRISP = np.array(list(itertools.product((0.0, 1.0), repeat=2)))


def test_cartesian_t_min_and_product_by_hand():
    x = np.array([[0.2, 0.9]])
    v = np.array([[0.5, 0.7, 1.0]])
    np.testing.assert_allclose(cartesian_t([x, v], 0.0), [[0.2, 0.2, 0.2, 0.5, 0.7, 0.9]])
    np.testing.assert_allclose(cartesian_t([x, v], 1.0),
                               [[0.1, 0.14, 0.2, 0.45, 0.63, 0.9]])
    # three classes: row-major order
    z = cartesian_t([[0.5, 1.0], [1.0, 0.5], [1.0, 0.25]], 1.0)
    expect = [a * b * c for a in (0.5, 1.0) for b in (1.0, 0.5) for c in (1.0, 0.25)]
    np.testing.assert_allclose(z[0], expect)


def test_shared_neuron_equals_three_argument_t():
    # y = S_ij T(x_i, v_j, w_ij): compare with an explicit double loop (s = 1)
    rng = np.random.default_rng(0)
    x = rng.uniform(size=(4, 3))
    v = rng.uniform(size=(4, 2))
    W = rng.uniform(size=(6, 1))
    layer = SharedWeightLayer([3, 2], 1, s_T=1.0, s_S=1.0, weights=W)
    for k in range(4):
        terms = [x[k, i] * v[k, j] * W[2 * i + j, 0] for i in range(3) for j in range(2)]
        expect = 1.0 - np.prod([1.0 - t for t in terms])
        assert layer.forward([x[k:k + 1], v[k:k + 1]])[0, 0] == pytest.approx(expect)
    assert layer.weight_slices().shape == (3, 2, 1)


def test_inhibitory_inputs_are_complemented_and_lower_the_output():
    np.testing.assert_allclose(apply_inhibition([0.2, 0.9], np.array([False, True])),
                               [0.2, 0.1])
    W = np.ones((2, 1))
    exc = SharedWeightLayer([2], 1, s_T=1.0, s_S=1.0, weights=W)
    inh = SharedWeightLayer([2], 1, s_T=1.0, s_S=1.0, weights=W,
                            inhibitory=[np.array([False, True])])
    lo = inh.forward([[[0.3, 0.2]]])[0, 0]
    hi = inh.forward([[[0.3, 0.8]]])[0, 0]
    assert hi < lo                                        # more input, less output
    assert exc.forward([[[0.3, 0.8]]])[0, 0] > exc.forward([[[0.3, 0.2]]])[0, 0]


def test_dnf_minterms_expand_partial_terms():
    np.testing.assert_array_equal(dnf_minterms([(1, None)], 2), [0, 0, 1, 1])   # x1
    np.testing.assert_array_equal(dnf_minterms([(0, 0, None), (1, 1, 1)], 3),
                                  [1, 1, 0, 0, 0, 0, 0, 1])


@pytest.mark.parametrize('s', [1e-6, 0.01, 1.0, 10.0, 1e4])
def test_every_two_variable_function_is_one_neuron(s):
    # the proposition of sec. 4.3, for all 16 Boolean functions of two variables
    for truth in itertools.product((0, 1), repeat=4):
        terms = [tuple(int(b) for b in f'{i:02b}') for i, t in enumerate(truth) if t]
        layer = synthesize_dnf(terms, 2, s=s)
        out = layer.forward(boolean_inputs(CRISP))[:, 0]
        np.testing.assert_allclose(out, truth, atol=1e-9)


def test_xor_learned_in_one_gradient_step():
    Z, y = boolean_training_set([0, 1, 1, 0])
    np.testing.assert_array_equal(Z, np.eye(4))          # Table 4.4
    layer = SharedWeightLayer([2, 2], 1, s_T=0.01, s_S=0.01, seed=1)
    layer.fit(boolean_inputs(CRISP), y, STTrainConfig(epochs=1, lr=0.5))
    np.testing.assert_allclose(layer.weights[:, 0], [0, 1, 1, 0], atol=1e-9)
    np.testing.assert_allclose(layer.forward(boolean_inputs(CRISP))[:, 0], [0, 1, 1, 0],
                               atol=1e-9)
    # fuzzy XOR: symmetric, 0.5 in the centre region is between the corners
    fx = layer.forward(boolean_inputs([[0.3, 0.7], [0.7, 0.3]]))[:, 0]
    assert fx[0] == pytest.approx(fx[1])


def test_shared_layer_learns_a_two_input_mapping():
    rng = np.random.default_rng(2)
    W_true = rng.uniform(0.1, 0.9, size=(6, 1))
    teacher = SharedWeightLayer([3, 2], 1, s_T=2.0, s_S=2.0, weights=W_true)
    x = rng.uniform(size=(40, 3))
    v = rng.uniform(size=(40, 2))
    B = teacher.forward([x, v])
    student = SharedWeightLayer([3, 2], 1, s_T=2.0, s_S=2.0, weights=np.full((6, 1), 0.5))
    hist = student.fit([x, v], B, STTrainConfig(epochs=400, lr=0.05))
    assert hist.sse[-1] < 1e-3 * hist.sse[0]


def test_bad_inputs():
    with pytest.raises(ValueError, match='every input class must have the same number of '
                                         r'rows, got \[2, 3\]'):
        cartesian_t([np.zeros((2, 2)), np.zeros((3, 2))])
    with pytest.raises(TypeError, match='inputs must be a non-empty sequence of arrays'):
        cartesian_t(np.zeros((2, 2)))
    with pytest.raises(ValueError, match=r'input class 1 must contain finite values in '
                                         r'\[0, 1\]'):
        cartesian_t([np.zeros((1, 2)), np.full((1, 2), 2.0)])
    with pytest.raises(ValueError, match=r"term 0 must have 2 entries in \{0, 1, None\}"):
        dnf_minterms([(1, 2)], 2)
    with pytest.raises(ValueError, match=r'input class sizes must be \[3, 2\], got \[2, 2\]'):
        SharedWeightLayer([3, 2], 1).forward([np.zeros((1, 2)), np.zeros((1, 2))])
    with pytest.raises(TypeError, match='inhibitory must be an array of bool'):
        apply_inhibition([0.1], [1])

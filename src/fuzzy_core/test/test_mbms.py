"""Tests of the MBMS incremental learner (Fig. 6.18), worked by hand."""

import numpy as np
import pytest

from fuzzy_core.compositions import maxmin
from fuzzy_core.mbms import MBMS, MBMSConfig, winner_readout


def _hand_example():
    # 4 pixels, 1 output, 4 examples; threshold 0.04.
    # pixel 0: background that never changes -> counter 1 (first darker than ref 0) -> reset
    # pixel 1: arm in examples 1 and 3, background in 0 and 2
    # pixel 2: white (0.0) always -> 'same' as the reference 0 every time, counter 0 -> reset
    # pixel 3: changes at every example -> counter == 4 -> reset
    X = np.array([
        [0.10, 0.10, 0.00, 0.20],
        [0.10, 0.60, 0.00, 0.90],
        [0.11, 0.10, 0.00, 0.30],
        [0.10, 0.62, 0.00, 0.95],
    ])
    Y = np.array([[0.30], [0.50], [0.40], [0.45]])
    return X, Y


def test_step_by_step_follows_fig_6_18():
    X, Y = _hand_example()
    learner = MBMS(4, 1)
    # example 0: every pixel but the white one is darker than the reference 0
    learner.partial_fit(X[0], Y[0])
    np.testing.assert_allclose(learner.reference, [0.10, 0.10, 0.00, 0.20])
    np.testing.assert_allclose(learner.raw_weights[:, 0], [0.30, 0.30, 0.00, 0.30])
    np.testing.assert_array_equal(learner.counter, [1, 1, 0, 1])
    # example 1: pixel 0 same (min(0.3, 0.5) = 0.3), pixel 1 darker (0.6 > 0.1 + 0.04):
    # becomes reference with weight 0.5, pixel 3 darker: weight 0.5
    learner.partial_fit(X[1], Y[1])
    np.testing.assert_allclose(learner.reference, [0.10, 0.60, 0.00, 0.90])
    np.testing.assert_allclose(learner.raw_weights[:, 0], [0.30, 0.50, 0.00, 0.50])
    np.testing.assert_array_equal(learner.counter, [1, 2, 0, 2])
    # example 2: pixel 0 same (|0.11 - 0.10| <= 0.04): min(0.3, 0.4); pixel 1 lighter:
    # counter only; pixel 3 lighter: counter only
    learner.partial_fit(X[2], Y[2])
    np.testing.assert_allclose(learner.reference, [0.10, 0.60, 0.00, 0.90])
    np.testing.assert_allclose(learner.raw_weights[:, 0], [0.30, 0.50, 0.00, 0.50])
    np.testing.assert_array_equal(learner.counter, [1, 3, 0, 3])
    # example 3: pixel 1 same (0.62 within 0.04 of 0.60): min(0.5, 0.45) = 0.45;
    # pixel 3 same (0.95 within 0.04 of 0.90 is false: 0.05 > 0.04) -> darker: weight 0.45
    learner.partial_fit(X[3], Y[3])
    np.testing.assert_allclose(learner.reference, [0.10, 0.60, 0.00, 0.95])
    np.testing.assert_allclose(learner.raw_weights[:, 0], [0.30, 0.45, 0.00, 0.45])
    np.testing.assert_array_equal(learner.counter, [1, 3, 0, 4])
    weights, filt = learner.finalize()
    # counter < 2 -> pixels 0 and 2 reset; counter == 4 examples -> pixel 3 reset
    np.testing.assert_array_equal(filt, [0.0, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(weights[:, 0], [0.0, 0.45, 0.0, 0.0])
    np.testing.assert_allclose(learner.weights, weights)
    np.testing.assert_allclose(learner.filter, filt)


def test_fit_equals_sequence_and_finalize_is_non_destructive():
    X, Y = _hand_example()
    a = MBMS(4, 1)
    w_fit, f_fit = a.fit(X, Y)
    b = MBMS(4, 1)
    for x, y in zip(X, Y, strict=True):
        b.partial_fit(x, y)
        b.finalize()            # finalising in between must not change the outcome
    np.testing.assert_allclose(b.weights, w_fit)
    np.testing.assert_allclose(b.filter, f_fit)


def test_threshold_is_configurable():
    # with threshold 0.1 the 0.05 step of pixel 3 in example 3 is 'same'
    X, Y = _hand_example()
    learner = MBMS(4, 1, MBMSConfig(threshold=0.1))
    learner.fit(X, Y)
    assert learner.reference[3] == pytest.approx(0.90)
    assert learner.counter[3] == 3


def test_several_outputs_share_reference_and_counter():
    rng = np.random.default_rng(3)
    X = rng.uniform(0, 1, size=(12, 9))
    Y = rng.uniform(0, 1, size=(12, 3))
    joint = MBMS(9, 3)
    joint.fit(X, Y)
    for j in range(3):
        single = MBMS(9, 1)
        single.fit(X, Y[:, j:j + 1])
        np.testing.assert_allclose(joint.weights[:, j], single.weights[:, 0])
        np.testing.assert_allclose(joint.filter, single.filter)


def test_round_trip_arrays():
    X, Y = _hand_example()
    learner = MBMS(4, 1)
    learner.fit(X[:2], Y[:2])
    clone = MBMS.from_arrays(learner.to_arrays())
    learner.fit(X[2:], Y[2:])
    clone.fit(X[2:], Y[2:])
    np.testing.assert_allclose(clone.weights, learner.weights)
    np.testing.assert_array_equal(clone.counter, learner.counter)


def test_bad_inputs():
    learner = MBMS(3, 2)
    with pytest.raises(ValueError, match=r'x must have shape \(3,\), got \(2,\)'):
        learner.partial_fit(np.zeros(2), np.zeros(2))
    with pytest.raises(ValueError, match=r'y must have shape \(2,\), got \(3,\)'):
        learner.partial_fit(np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r'x must contain finite values in \[0, 1\]'):
        learner.partial_fit(np.array([0.0, 1.5, 0.0]), np.zeros(2))
    with pytest.raises(ValueError, match='threshold must be a finite number >= 0, got -0.1'):
        MBMSConfig(threshold=-0.1)
    with pytest.raises(ValueError, match='n_inputs must be >= 1, got 0'):
        MBMS(0, 1)
    with pytest.raises(TypeError, match='n_outputs must be an int, got float'):
        MBMS(2, 1.0)


def test_listing_rule_resets_the_most_changed_pixels():
    # 4 pixels, 4 examples: no pixel changes in every example (largest counter 3 < 4).
    # pixel 0: 0.5, 0.0, 0.5, 0.0 -> darker, lighter, same, lighter: counter 3
    # pixel 1: 0.5, 0.5, 0.5, 0.0 -> darker, same, same, lighter: counter 2
    # pixel 2: 0.0 always: counter 0
    # pixel 3: 0.2, 0.6, 0.0, 0.6 -> darker, darker, lighter, same: counter 3
    X = np.array([[0.5, 0.5, 0.0, 0.2],
                  [0.0, 0.5, 0.0, 0.6],
                  [0.5, 0.5, 0.0, 0.0],
                  [0.0, 0.0, 0.0, 0.6]])
    Y = np.array([[0.3], [0.5], [0.2], [0.4]])
    fig = MBMS(4, 1)
    fig.fit(X, Y)
    np.testing.assert_array_equal(fig.counter, [3, 2, 0, 3])
    # weights by hand: pixel 0 = 0.3 then min(0.3, 0.2) = 0.2; pixel 1 = 0.3, min with 0.5
    # and 0.2 -> 0.2; pixel 3 = 0.3, then 0.5 (darker), then min(0.5, 0.4) = 0.4
    np.testing.assert_allclose(fig.raw_weights[:, 0], [0.2, 0.2, 0.0, 0.4])
    # Fig. 6.18: counter < 2 (pixel 2) or == 4 examples (none)
    np.testing.assert_array_equal(fig.filter, [1.0, 1.0, 0.0, 1.0])
    lst = MBMS(4, 1, MBMSConfig(changed_every_example='max_counter'))
    lst.fit(X, Y)
    # listing: counter <= 1 (pixel 2) or == max(counter) = 3 (pixels 0 and 3)
    np.testing.assert_array_equal(lst.filter, [0.0, 1.0, 0.0, 0.0])
    np.testing.assert_allclose(lst.weights[:, 0], [0.0, 0.2, 0.0, 0.0])


def test_both_rules_agree_when_a_pixel_changed_in_every_example():
    X, Y = _hand_example()                    # counters [1, 3, 0, 4], 4 examples
    a = MBMS(4, 1)
    b = MBMS(4, 1, MBMSConfig(changed_every_example='max_counter'))
    a.fit(X, Y)
    b.fit(X, Y)
    np.testing.assert_array_equal(a.filter, b.filter)


def test_winner_readout_outputs_the_weight_of_the_winning_synapse():
    # min(x, w) = (0.5, 0.2): synapse 0 wins; MAX-MIN gives 0.5, outmbms its weight 0.9
    x = np.array([0.5, 0.3])
    W = np.array([[0.9, 0.1], [0.2, 0.3]])
    # column 1: min = (0.1, 0.3): synapse 1 wins with weight 0.3 (= MAX-MIN, x >= w)
    np.testing.assert_allclose(winner_readout(x, W), [0.9, 0.3])
    np.testing.assert_allclose(maxmin(x, W), [0.5, 0.3])
    # a tie goes to the first synapse (the listing replaces only on a strictly larger value)
    assert winner_readout([0.5, 0.5], [[0.7], [0.6]]).tolist() == [0.7]
    # nothing wins (all contributions 0): 0
    assert winner_readout([0.0, 0.0], [[0.7], [0.6]]).tolist() == [0.0]
    # with the product t-norm (s = 1) the winner is argmax x*w: 0.5*0.9 > 0.3*0.2
    assert winner_readout(x, W[:, :1], s=1.0).tolist() == [0.9]
    # (p, m) input gives (p, n)
    assert winner_readout(np.stack([x, x]), W).shape == (2, 2)


def test_mbms_predict_both_readouts():
    X, Y = _hand_example()
    learner = MBMS(4, 1)
    learner.fit(X, Y)                           # final weights (0, 0.45, 0, 0)
    x = np.array([0.0, 0.3, 0.0, 0.0])
    assert learner.predict(x).tolist() == pytest.approx([0.3])            # min(0.3, 0.45)
    assert learner.predict(x, readout='winner').tolist() == pytest.approx([0.45])
    with pytest.raises(ValueError, match="readout must be one of \\['maxmin', 'winner'\\], "
                                         "got 'sum'"):
        learner.predict(x, readout='sum')


def test_rule_survives_round_trip_and_bad_rule_is_refused():
    learner = MBMS(2, 1, MBMSConfig(changed_every_example='max_counter'))
    learner.partial_fit(np.array([0.5, 0.0]), np.array([0.3]))
    clone = MBMS.from_arrays(learner.to_arrays())
    assert clone.config.changed_every_example == 'max_counter'
    old = {k: v for k, v in learner.to_arrays().items() if k != 'changed_every_example'}
    assert MBMS.from_arrays(old).config.changed_every_example == 'n_examples'
    with pytest.raises(ValueError, match="changed_every_example must be one of "
                                         "\\['n_examples', 'max_counter'\\], got 'all'"):
        MBMSConfig(changed_every_example='all')
    with pytest.raises(ValueError, match='W must'):
        winner_readout([0.5], [[1.5]])

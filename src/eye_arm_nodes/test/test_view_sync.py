"""The pairing of two cameras' eyes by nearest stamps (cores/view_sync.py)."""
import numpy as np
import pytest

from eye_arm_nodes.cores.view_sync import View, ViewPairer


def eye(value, shape=(1, 2)):
    return np.full(shape, float(value))


def test_each_first_eye_is_paired_with_the_nearest_second_eye_once_a_later_one_came():
    # first camera at 0.00, 0.05, 0.10 s; second camera 20 ms later each time
    p = ViewPairer(0.1)
    out = []
    for t in (0.0, 0.05, 0.10):
        out += p.add('first', View(t, eye(t)))
        out += p.add('second', View(t + 0.02, eye(t + 0.02)))
    assert [round(x.skew, 6) for x in out] == [0.02, 0.02, 0.02]
    # the eye of 0.05 is stacked over the second eye of 0.07 (not of 0.02, the newest at 0.05)
    assert out[1].eye[0, 0] == 0.05 and out[1].eye[1, 0] == pytest.approx(0.07)
    assert out[1].older.t == 0.05        # the first view is the older: its stamp stamps it


def test_the_older_of_the_two_views_stamps_the_pair():
    p = ViewPairer(0.1)
    p.add('second', View(0.97, eye(1), stamp='s'))
    pairs = p.add('first', View(1.0, eye(0), stamp='f'))
    assert pairs == []                   # 0.97 is within tolerance, but a nearer one may come
    pairs = p.add('second', View(1.04, eye(2), stamp='s2'))
    assert len(pairs) == 1 and pairs[0].older.stamp == 's'   # 0.97 is nearer than 1.04
    assert pairs[0].skew == pytest.approx(0.03)


def test_a_first_eye_without_a_second_view_in_tolerance_is_given_up_once_the_stream_moved_on():
    p = ViewPairer(0.05)
    p.add('second', View(0.0, eye(1)))
    assert p.add('first', View(0.2, eye(0))) == []      # no second near 0.2 yet: waits
    assert p.unpaired == 0
    assert p.add('first', View(0.3, eye(0))) == []      # 0.3 > 0.2 + 0.05: 0.2 is given up
    assert p.unpaired == 1
    pairs = p.add('second', View(0.31, eye(3)))
    assert [x.older.t for x in pairs] == [0.3]


def test_eyes_of_another_shape_are_not_stacked():
    p = ViewPairer(0.1)
    p.add('second', View(0.0, eye(1, (2, 2))))
    assert p.add('first', View(0.0, eye(0))) == []
    assert p.unpaired == 1


def test_a_second_eye_that_arrives_out_of_order_is_sorted_into_place():
    p = ViewPairer(0.1)
    p.add('second', View(1.06, eye(6)))
    p.add('second', View(1.01, eye(1)))      # taken earlier, arrives later
    pairs = p.add('first', View(1.0, eye(0)))
    assert len(pairs) == 1 and pairs[0].eye[1, 0] == 1.0 and pairs[0].older.t == 1.0
    # the second eye of 1.06 stays for the next first eye
    assert [x.eye[1, 0] for x in p.add('first', View(1.05, eye(0)))] == [6.0]


def test_a_full_queue_counts_the_eye_that_falls_out():
    p = ViewPairer(10.0, depth=2)
    for t in (0.0, 0.1, 0.2):
        p.add('first', View(t, eye(0)))
    assert p.unpaired == 1


@pytest.mark.parametrize('bad', [0.0, -1.0, float('nan'), float('inf')])
def test_tolerance_must_be_positive_and_finite(bad):
    with pytest.raises(ValueError, match='tolerance'):
        ViewPairer(bad)


def test_which_must_name_a_view():
    with pytest.raises(ValueError, match="'first' or 'second'"):
        ViewPairer(0.1).add('third', View(0.0, eye(0)))

"""One source of units and spans, and the one plotting module of the reports."""
from __future__ import annotations

import math

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from eye_arm_nodes.cores.brain import EyeArmBrain  # noqa: E402
from eye_arm_nodes.experiments.scoring import errors_si, report_scale  # noqa: E402
from eye_arm_nodes.report import plots  # noqa: E402
from rtx_sim import commands  # noqa: E402


def test_spans_are_those_of_the_command_mapping():
    # independent: what to_joint moves a joint by when its command goes from 0 to 1
    lo = commands.to_joint('rtx', [0.0, 0.0, 0.0])
    hi = commands.to_joint('rtx', [1.0, 1.0, 1.0])
    for i, joint in enumerate(('shoulder', 'elbow', 'z')):
        assert commands.joint_span(joint, 'si') == pytest.approx(abs(hi[i] - lo[i]))
    assert commands.joint_span('shoulder') == pytest.approx(math.degrees(math.pi))
    assert commands.joint_span('z') == pytest.approx(1000.0 * abs(hi[2] - lo[2]))
    assert [commands.joint_unit(j) for j in ('shoulder', 'elbow', 'z')] == ['deg', 'deg', 'mm']
    with pytest.raises(ValueError, match='joint must be one of'):
        commands.joint_span('wrist')
    with pytest.raises(ValueError, match="unit must be 'report' or 'si'"):
        commands.joint_span('z', 'inch')


def test_the_brain_and_the_experiments_take_the_same_spans():
    brain = EyeArmBrain(('shoulder', 'elbow', 'z'))
    si = brain.to_si(np.ones(3))
    np.testing.assert_allclose(si, [math.pi, math.pi, 0.85 - 0.25])   # ZED_STROKE_3D
    # the report units are the SI spans in degrees and millimetres
    np.testing.assert_allclose(report_scale(('shoulder', 'elbow', 'z')),
                               [math.degrees(si[0]), math.degrees(si[1]), 1000.0 * si[2]])
    # a z error of a tenth of the stroke is 60 mm, an elbow error of 0.1 is 18 deg
    assert errors_si(np.array([[0.5, 0.6, 0.1]]), np.array([[0.5, 0.5, 0.0]]),
                     ('shoulder', 'elbow', 'z')) == pytest.approx([0.0, 18.0, 60.0])


def test_draw_map_convention():
    fig, (a, b, c) = plt.subplots(1, 3)
    plots.draw_map(fig, a, np.array([[-1.0, 0.5]]), 'signed')
    plots.draw_map(fig, b, np.array([[0.2, 0.4]]), 'unsigned')
    plots.draw_map(fig, c, np.array([[0.2, 0.4]]), 'fuzzy', signed=False, value_range=(0, 1))
    signed, unsigned, fuzzy = (ax.images[0] for ax in (a, b, c))
    assert signed.get_cmap().name == 'RdBu_r' and signed.get_clim() == (-1.0, 1.0)
    assert unsigned.get_cmap().name == 'gray_r'          # dark = high
    assert unsigned.get_clim() == pytest.approx((0.2, 0.4))
    assert fuzzy.get_clim() == (0.0, 1.0)
    assert a.get_xticks().size == 0 and a.get_title() == 'signed'
    with pytest.raises(ValueError, match='2-D array of finite numbers'):
        plots.draw_map(fig, a, np.array([np.nan, 1.0]), 'bad')
    plt.close(fig)


def test_plots_write_pngs(tmp_path):
    rng = np.random.default_rng(0)
    Y, P = rng.uniform(size=(6, 2)), rng.uniform(size=(6, 2))
    plots.plot_outputs([('m', Y, P)], ('shoulder', 'elbow'), tmp_path / 'a.png')
    plots.plot_outputs_against_targets([('m', {'train': (Y, P), 'test': (Y[:2], P[:2])})],
                                       ('shoulder', 'elbow'), tmp_path / 'b.png')
    plots.plot_maps([('w', rng.normal(size=6)), ('x', rng.uniform(size=6))], (2, 3),
                    tmp_path / 'c.png')
    plots.plot_weight_grid([('classic', rng.normal(size=(6, 2)), False),
                            ('maxmin', rng.uniform(size=(6, 2)), True)],
                           ('shoulder', 'elbow'), 3, tmp_path / 'd.png', 'weights')
    assert plots.plot_history({'classic': [1.0, 0.5]}, tmp_path / 'e.png')
    assert not plots.plot_history({'maxmin': [0.1]}, tmp_path / 'f.png')
    plots.plot_tracking({'master': (np.arange(4.0), Y[:4]), 'apprentice': (np.arange(4.0), P[:4])},
                        [('follow', 0.0, 3.0)], ('shoulder', 'elbow'), tmp_path / 'g.png')
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written == ['a.png', 'b.png', 'c.png', 'd.png', 'e.png', 'g.png']
    assert all((tmp_path / n).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' for n in written)
    with pytest.raises(ValueError, match='at least one map'):
        plots.plot_maps([], (2, 3), tmp_path / 'h.png')


def test_the_report_plots_and_tabulates_the_live_learning_curve_it_recorded(tmp_path):
    """The progress messages of a run (normalised CV RMSE) become figures in report units,
    one point per count of examples (the newest message's), and live_learning.png."""
    from eye_arm_nodes.report.run_report import RunRecord, load_record, save_record, write_report
    rng = np.random.default_rng(2)
    brain = EyeArmBrain(('shoulder', 'elbow'))
    for i in range(6):
        brain.add_example('train' if i < 5 else 'test', rng.uniform(0, 1, (12, 16)),
                          [0.1 * i + 0.1, 0.5])
    brain.train('mbms')
    brain.save(tmp_path / 'memory' / 'gen-000001')
    nan = float('nan')

    def message(n, mbms, rbf_n, rbf):
        return {'n_examples': n, 'cv_folds': 2, 'joints': ['shoulder', 'elbow'],
                'kinds': ['mbms', 'rbf'], 'n_fitted': [n, rbf_n],
                'current': [True, rbf_n == n], 'cv_rmse': [mbms, rbf], 'serving': 'mbms'}

    learning = [message(1, [nan, nan], 0, [nan, nan]), message(2, [0.1, 0.2], 0, [nan, nan]),
                message(3, [0.05, 0.1], 2, [0.5, 0.25]), message(3, [0.05, 0.1], 3, [0.2, 0.1])]
    record = RunRecord('2d', tmp_path, tmp_path / 'memory' / 'gen-000001', None,
                       learning=learning)
    save_record(record)
    report, figures = write_report(load_record(tmp_path))
    live = figures['live_learning']
    assert live['cv_folds'] == 2
    assert live['models']['mbms']['n'] == [2, 3]
    np.testing.assert_allclose(live['models']['mbms']['cv_rmse'], [[18.0, 36.0], [9.0, 18.0]])
    assert live['models']['rbf']['n'] == [2, 3]
    np.testing.assert_allclose(live['models']['rbf']['cv_rmse'], [[90.0, 45.0], [36.0, 18.0]])
    text = report.read_text()
    assert '| rbf | 3 | 36.00 | 18.00 |' in text and '(live_learning.png)' in text
    assert (tmp_path / 'live_learning.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'

"""Tests of experiment 8, the pose plans (quick settings: the verdicts are not meaningful)."""
from __future__ import annotations

import json
import re

import numpy as np
import pytest

from eye_arm_nodes.experiments import cli, pose_plans
from eye_arm_nodes.experiments.data import split_mask
from eye_arm_nodes.experiments.report import VERDICTS
from rtx_sim import commands, poses

try:
    from rtx_sim import World
    World('scene_2d').render('human_overhead')
    HAVE_GL = True
except Exception:  # noqa: BLE001 - any GL failure means: skip rendering tests
    HAVE_GL = False


def test_thesis_plan_of_88_is_the_thesis_session():
    # 97 serpentine poses, TINMAN's 9 held out (sec. 6.1.4)
    full = poses.teaching_poses('2d', 97, seed=2)
    np.testing.assert_array_equal(pose_plans.thesis_plan(88, 2), full[split_mask(97, 9)])
    assert pose_plans.thesis_plan(22, 0).shape == (22, 2)
    assert pose_plans.thesis_plan(44, 0).shape == (44, 2)


def test_held_out_poses_are_uniform_in_range_and_independent_of_the_plans():
    lim = commands.command_range('2d')
    p = pose_plans.held_out_poses(4000, 0)
    assert np.all(p >= lim[:, 0]) and np.all(p <= lim[:, 1])
    # uniform: each half of each command holds about half of them (binomial sd ~0.008)
    for k in range(2):
        assert 0.47 < np.mean(p[:, k] < lim[k].mean()) < 0.53
    np.testing.assert_array_equal(pose_plans.held_out_poses(10, 1),
                                  pose_plans.held_out_poses(10, 1))
    small = pose_plans.held_out_poses(60, 0)
    for plan in ('thesis', 'covering'):
        taught = poses.teaching_poses('2d', 97, 0, plan=plan)
        d = np.linalg.norm(small[:, None] - taught[None], axis=-1).min(axis=1)
        assert np.all(d > 0)                     # no held-out pose is a taught one


def _numbers(obj, out):
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.extend(float(x) for x in re.findall(r'\d+(?:\.\d+)?', str(k)))
            _numbers(v, out)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            _numbers(v, out)
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.append(float(obj))


_REFS = re.compile(r'(?:Figs?\.|eqs?\.|secs?\.)\s*\d+(?:\.\d+)*(?:[-,]\s*\d+(?:\.\d+)*)*')


@pytest.mark.skipif(not HAVE_GL, reason='no offscreen OpenGL (set MUJOCO_GL=egl)')
def test_quick_run_report_and_json(tmp_path):
    assert 'pose_plans' in cli.EXPERIMENTS
    assert cli.main(['--quick', '--only', 'pose_plans', '--out', str(tmp_path)]) == 0
    data = json.loads((tmp_path / 'figures.json').read_text())
    exp = data['experiments']['pose_plans']
    fig = exp['figures']
    budgets = fig['budgets']
    assert budgets == list(pose_plans.QUICK_BUDGETS)
    for plan in pose_plans.PLANS:
        for model in pose_plans.MODELS:
            curve = fig['curves'][plan][model]
            assert len(curve['rmse_mean']) == len(budgets)
            per = np.array(curve['rmse_per_seed'], dtype=float)     # budget, seed, joint
            np.testing.assert_allclose(per.mean(axis=1), curve['rmse_mean'], atol=1e-4)
    # the active plan is nested: its smaller budgets are prefixes (same examples scored)
    seed_fig = fig['per_seed'][str(fig['seeds'][0])]
    spans = [s['coverage']['shoulder_span'] for s in seed_fig['active']]
    assert all(a[0] >= b[0] and a[1] <= b[1] for a, b in zip(spans, spans[1:], strict=False))
    # the covering plan reaches both ends of each command at every budget
    lim = commands.command_range('2d')
    for s in seed_fig['covering']:
        assert s['coverage']['shoulder_span'] == pytest.approx(lim[0].tolist())
        assert s['coverage']['elbow_span'] == pytest.approx(lim[1].tolist())
    assert len(exp['claims']) == 4
    text = (tmp_path / 'report.md').read_text()
    leaves: list[float] = []
    _numbers(fig, leaves)
    for c in exp['claims']:
        assert c['agree'] in VERDICTS
        assert c['measured'] in text
        for part in ('measured', 'why'):
            for token in re.findall(r'\d+(?:\.\d+)?', _REFS.sub('', c[part])):
                tol = 0.5 * 10 ** -(len(token.split('.')[1]) if '.' in token else 0) + 1e-9
                assert any(abs(abs(v) - float(token)) <= tol for v in leaves), (token, c[part])
    for img in exp['images']:
        assert (tmp_path / img).stat().st_size > 1000

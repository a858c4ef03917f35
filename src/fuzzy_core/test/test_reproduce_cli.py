import json
import math
import sys
import types

import numpy as np
import pytest

from fuzzy_core.reproduce import cli

MINE = ['appendix_c', 'fre_examples', 'posture']


def test_discover_finds_r_modules():
    names = cli.discover()
    for n in MINE:
        assert 'r_' + n in names
    assert all(n.startswith('r_') for n in names)
    assert 'cli' not in names


def test_run_my_reproductions_and_report(tmp_path):
    rc = cli.main(['--out', str(tmp_path), '--only', 'posture',
                   '--only', 'r_fre_examples,appendix_c'])
    assert rc == 0
    data = json.loads((tmp_path / 'figures.json').read_text())
    assert sorted(data) == ['r_appendix_c', 'r_fre_examples', 'r_posture']
    for name, res in data.items():
        assert res['agrees'] is True, name
        for img in res['images']:
            assert (tmp_path / img).stat().st_size > 1000
    report = (tmp_path / 'report.md').read_text()
    assert report.count('\n## ') == 3
    assert '3 of 3 reproductions agree' in report
    assert '![posture.png](posture.png)' in report
    assert not list(tmp_path.glob('.*.tmp'))
    # thesis figures, independently of the module's own agreement flag
    post = data['r_posture']['figures']
    assert post['maxmin'] == [0.3, 0.8, 0.3]
    assert post['st_s1e6_rounded_1dp'] == [0.1, 1.0, 0.1]
    fre = data['r_fre_examples']['figures']['sec_6_3_2']
    assert fre['W_alpha'] == [1.0, 0.4] and fre['W_alpha_m'] == [0.9, 0.4]


def test_unknown_name_is_usage_error(tmp_path, capsys):
    assert cli.main(['--out', str(tmp_path), '--only', 'nope']) == 2
    assert "unknown reproduction 'nope'" in capsys.readouterr().out


def test_failing_module_is_reported(tmp_path, monkeypatch):
    mod = types.ModuleType('fuzzy_core.reproduce.r_zz_fail')

    def run(outdir):
        raise RuntimeError('boom')

    mod.run = run
    bad = types.ModuleType('fuzzy_core.reproduce.r_zz_bad')
    bad.run = lambda outdir: {'title': 'missing keys'}
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    monkeypatch.setitem(sys.modules, bad.__name__, bad)
    monkeypatch.setattr(cli, 'discover', lambda: ['r_zz_bad', 'r_zz_fail'])
    assert cli.main(['--out', str(tmp_path)]) == 1
    data = json.loads((tmp_path / 'figures.json').read_text())
    assert 'RuntimeError: boom' in data['r_zz_fail']['error']
    assert "lacks keys ['claim', 'figures', 'agrees']" in data['r_zz_bad']['error']
    assert 'Agreement: ERROR' in (tmp_path / 'report.md').read_text()


def test_list(capsys):
    assert cli.main(['--list']) == 0
    assert 'posture' in capsys.readouterr().out.split()


def test_jsonable():
    out = cli._jsonable({'a': np.arange(2), 'b': (np.float64(0.5), math.inf), 3: np.bool_(True)})
    assert out == {'a': [0, 1], 'b': [0.5, 'inf'], '3': True}
    json.dumps(out)


def test_console_script_declared():
    from pathlib import Path
    setup = (Path(cli.__file__).resolve().parents[2] / 'setup.py').read_text()
    assert "'reproduce = fuzzy_core.reproduce.cli:main'" in setup


def _fake(monkeypatch, name, result):
    mod = types.ModuleType(f'fuzzy_core.reproduce.{name}')
    mod.run = lambda outdir: result
    monkeypatch.setitem(sys.modules, mod.__name__, mod)


def test_verdict_rows_can_say_no_and_decide_the_summary(tmp_path, monkeypatch, capsys):
    from fuzzy_core.reproduce import NO_FIGURE, NOT_IN_SEED, verdict

    no = [verdict('s within 1% of the printed 10', 10.0, 10.3, abs(10.3 / 10 - 1) <= 0.01),
          verdict('withheld SSE', NOT_IN_SEED, 0.7, None)]
    none = [verdict('a claim without a number', NO_FIGURE, 1.0, None)]
    yes = [verdict('W equals the printed (1, 0.4)', [1.0, 0.4], [1.0, 0.4], True)]
    assert [r['verdict'] for r in no] == ['no', 'not in the seed copy']
    base = {'title': 'T', 'claim': 'c', 'figures': {}}
    _fake(monkeypatch, 'r_zz_no', {**base, 'title': 'No', 'agrees': False, 'verdicts': no})
    _fake(monkeypatch, 'r_zz_none', {**base, 'title': 'None', 'agrees': None,
                                     'verdicts': none})
    _fake(monkeypatch, 'r_zz_yes', {**base, 'title': 'Yes', 'agrees': True, 'verdicts': yes})
    # a module whose agrees does not follow from its rows is an error, not a 'yes'
    _fake(monkeypatch, 'r_zz_liar', {**base, 'title': 'Liar', 'agrees': True, 'verdicts': no})
    monkeypatch.setattr(cli, 'discover', lambda: ['r_zz_liar', 'r_zz_no', 'r_zz_none',
                                                  'r_zz_yes'])
    assert cli.main(['--out', str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert 'zz_no                        DIFFERS' in out
    assert 'zz_none                      no figure' in out
    assert 'zz_yes                       agrees' in out
    assert '    no                   s within 1% of the printed 10' in out
    report = (tmp_path / 'report.md').read_text()
    assert ('1 of 4 reproductions agree with the thesis (1 differ, 1 have no thesis figure '
            'to compare, 1 raised).') in report
    assert '| s within 1% of the printed 10 | 10.0 | 10.3 | no |' in report
    assert '| withheld SSE | not in the seed copy | 0.7 | not in the seed copy |' in report
    assert '**Agreement: no figure to compare**' in report
    data = json.loads((tmp_path / 'figures.json').read_text())
    assert "agrees=True but its verdict rows give False" in data['r_zz_liar']['error']


def test_verdict_refuses_inconsistent_rows():
    from fuzzy_core.reproduce import NOT_IN_SEED, agreement, verdict

    with pytest.raises(ValueError, match="cannot have a verdict"):
        verdict('x', NOT_IN_SEED, 1.0, True)
    with pytest.raises(ValueError, match='needs ok=True or ok=False'):
        verdict('x', 0.5, 1.0, None)
    assert agreement([verdict('a', 1, 1, True), verdict('b', 1, 2, False)]) is False

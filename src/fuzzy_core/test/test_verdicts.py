"""The claim/verdict/report framework shared by the reproductions and the experiments."""
from __future__ import annotations

import json

import pytest

from fuzzy_core import reproduce
from fuzzy_core.reproduce import verdicts as v


def test_verdict_word_follows_the_comparison_or_names_what_is_missing():
    assert v.verdict_word(0.25, True) == 'yes'
    assert v.verdict_word(0.25, False) == 'no'
    assert v.verdict_word(v.NO_FIGURE, None) == 'no figure to compare'
    assert v.verdict_word(v.NOT_IN_SEED, None) == 'not in the seed copy'
    with pytest.raises(ValueError, match='cannot have a verdict'):
        v.verdict_word(v.NO_FIGURE, True)
    with pytest.raises(ValueError, match='needs ok=True or ok=False'):
        v.verdict_word(3.0, None)


def test_the_reproductions_use_the_shared_rows():
    row = reproduce.verdict('SSE below 0.01', 0.01, 0.02, False)
    assert row == {'claim': 'SSE below 0.01', 'thesis': 0.01, 'ours': 0.02, 'verdict': 'no'}
    assert reproduce.VERDICTS == ('yes', 'no', 'no figure to compare', 'not in the seed copy')
    assert reproduce.agreement is v.agreement


def test_check_verdict_accepts_each_report_its_own_words():
    assert v.check_verdict('partly', v.EXPERIMENT_VERDICTS) == 'partly'
    with pytest.raises(ValueError, match="got 'partly'"):
        v.check_verdict('partly', v.REPRODUCTION_VERDICTS)
    with pytest.raises(ValueError, match="got 'not in the seed copy'"):
        v.check_verdict(v.NOT_IN_SEED, v.EXPERIMENT_VERDICTS)
    with pytest.raises(ValueError, match='are not in'):
        v.check_verdict('yes', ('yes', 'maybe'))
    with pytest.raises(ValueError, match='agree must be one of'):
        v.claim_row('c', 'm', 'maybe')
    assert v.claim_row('c', 'm', 'no', 'w') == {'claim': 'c', 'measured': 'm', 'agree': 'no',
                                                'why': 'w'}


@pytest.mark.parametrize(('words', 'expected'), [
    (['yes', 'no figure to compare'], True),
    (['yes', 'no'], False),
    (['partly', 'no figure to compare'], None),
    (['not in the seed copy'], None),
])
def test_agreement(words, expected):
    assert v.agreement({'verdict': w} for w in words) is expected
    assert v.agreement(({'agree': w} for w in words), key='agree') is expected


def test_tally_counts_every_word_and_refuses_an_uncounted_one():
    words = ['no', 'yes', 'partly', 'no', 'no figure to compare', 'no']
    count = v.tally(words, v.EXPERIMENT_VERDICTS)
    assert list(count) == list(v.EXPERIMENT_VERDICTS)
    assert count == {w: sum(1 for x in words if x == w) for w in v.EXPERIMENT_VERDICTS}
    assert sum(count.values()) == len(words)
    with pytest.raises(ValueError, match='not among the counted'):
        v.tally(['not in the seed copy'], v.EXPERIMENT_VERDICTS)


def test_markdown_cell_escapes_pipes_and_newlines():
    assert v.markdown_cell('a|b\nc') == 'a\\|b c'
    assert v.markdown_cell({'x': [1, 2]}) == '{"x": [1, 2]}'


def test_write_report_files_writes_sorted_json_and_the_text(tmp_path):
    report, data = v.write_report_files(tmp_path, {'b': {'d': 1, 'c': 2.5}, 'a': []}, '# T')
    assert report.read_text() == '# T'
    text = data.read_text()
    assert json.loads(text) == {'a': [], 'b': {'c': 2.5, 'd': 1}}
    assert text.index('"a"') < text.index('"b"') and text.index('"c"') < text.index('"d"')
    assert text.endswith('}\n')
    with pytest.raises(TypeError):
        v.write_report_files(tmp_path / 'x', {'a': object()}, '# T')
    assert not (tmp_path / 'x').exists()

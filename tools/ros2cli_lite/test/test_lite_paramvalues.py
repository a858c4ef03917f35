"""Parameter value parsing, labels and dump nesting."""

import pytest
from rcl_interfaces.msg import ParameterValue

from ros2cli_lite import paramvalues as pv


@pytest.mark.parametrize(('text', 'kind', 'python'), [
    ('5', pv.INTEGER, 5), ('-3', pv.INTEGER, -3), ('1.5', pv.DOUBLE, 1.5),
    ('true', pv.BOOL, True), ('False', pv.BOOL, False), ('foo', pv.STRING, 'foo'),
    ('[1, 2]', pv.INTEGER_ARRAY, [1, 2]), ('[1, 2.5]', pv.DOUBLE_ARRAY, [1.0, 2.5]),
    ('[a, b]', pv.STRING_ARRAY, ['a', 'b']), ('[true, false]', pv.BOOL_ARRAY, [True, False]),
    ('[1, a]', pv.STRING, '[1, a]'), ('{a: 1}', pv.STRING, '{a: 1}'), ('', pv.STRING, ''),
    ("'5'", pv.STRING, '5'),
])
def test_from_text(text, kind, python):
    value = pv.from_text(text)
    assert value.type == kind
    assert pv.to_python(value) == python


@pytest.mark.parametrize(('value', 'line'), [
    (ParameterValue(type=pv.INTEGER, integer_value=5), 'Integer value is: 5'),
    (ParameterValue(type=pv.STRING, string_value='foo'), 'String value is: foo'),
    (ParameterValue(type=pv.DOUBLE, double_value=1.5), 'Double value is: 1.5'),
    (ParameterValue(type=pv.BOOL, bool_value=True), 'Boolean value is: True'),
    (ParameterValue(type=pv.STRING_ARRAY, string_array_value=['a']),
     "String values are: ['a']"),
    (ParameterValue(type=pv.NOT_SET), 'Parameter not set.'),
])
def test_get_line(value, line):
    assert pv.get_line(value) == line


def test_hide_type():
    assert pv.get_line(ParameterValue(type=pv.INTEGER, integer_value=5), hide_type=True) == '5'


def test_from_python_rejects_other_values():
    with pytest.raises(TypeError, match='a parameter holds a bool, int, float, str'):
        pv.from_python({'a': 1})
    assert pv.to_python(pv.from_python(b'ab')) == b'ab'


def test_nest_parameters():
    names = ['qos_overrides./x.publisher.depth', 'qos_overrides./x.publisher.history', 'a']
    assert pv.nest_parameters(names, [10, 'keep_last', 1]) == {
        'qos_overrides': {'/x': {'publisher': {'depth': 10, 'history': 'keep_last'}}}, 'a': 1}
    with pytest.raises(ValueError, match='names and values must have the same length, got 1 '
                                         'and 0'):
        pv.nest_parameters(['a'], [])

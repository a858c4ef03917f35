"""Message <-> plain/YAML conversion, truncation and abbreviation (no rclpy.init needed)."""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, Pose, Quaternion
from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rcl_interfaces.msg import ParameterDescriptor
from sensor_msgs.msg import CameraInfo, Image, JointState
from std_msgs.msg import (
    Byte,
    ByteMultiArray,
    Float32,
    Float32MultiArray,
    Float64MultiArray,
    Header,
    String,
    UInt8,
)
import yaml

from ros2cli_lite import msgconv
from ros2cli_lite.errors import CliError
from ros2cli_lite.msgconv import YamlOptions

FULL = YamlOptions(truncate_length=None)
finite = st.floats(allow_nan=False, allow_infinity=False, width=64)


def naive_truncate(items, n):
    """Reference: ros2cli keeps the first n items and appends '...' when longer than n."""
    if n is None or len(items) <= n:
        return list(items)
    return list(items[:n]) + ['...']


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, max_size=40), st.one_of(st.none(), st.integers(0, 45)))
def test_sequence_truncation_matches_reference(values, n):
    msg = Float64MultiArray(data=values)
    assert msgconv.message_to_dict(msg, YamlOptions(truncate_length=n))['data'] == \
        naive_truncate([float(v) for v in values], n)


@settings(max_examples=60, deadline=None)
@given(st.text(max_size=30), st.one_of(st.none(), st.integers(0, 35)))
def test_string_truncation_matches_reference(text, n):
    out = msgconv.message_to_dict(String(data=text), YamlOptions(truncate_length=n))['data']
    expected = text if n is None or len(text) <= n else text[:n] + '...'
    assert out == expected


def test_fixed_array_is_truncated_like_a_sequence():
    info = CameraInfo(k=np.arange(9, dtype=float))
    assert msgconv.message_to_dict(info, YamlOptions(truncate_length=2))['k'] == [0.0, 1.0, '...']
    assert msgconv.message_to_dict(info, FULL)['k'] == [float(i) for i in range(9)]


def test_no_arr_descriptions_for_the_three_array_kinds():
    opts = YamlOptions(no_arr=True)
    info = msgconv.message_to_dict(CameraInfo(d=[1.0, 2.0]), opts)
    assert info['d'] == '<sequence type: double, length: 2>'
    assert info['k'] == '<array type: double[9]>'
    descriptor = msgconv.message_to_dict(ParameterDescriptor(), opts)
    assert descriptor['floating_point_range'] == (
        '<sequence type: rcl_interfaces/msg/FloatingPointRange[1], length: 0>')
    # arrays inside nested messages are abbreviated too
    joint = msgconv.message_to_dict(JointState(name=['a']), opts)
    assert joint['name'] == '<sequence type: string, length: 1>'
    assert joint['header'] == {'stamp': {'sec': 0, 'nanosec': 0}, 'frame_id': ''}


def test_no_str_replaces_strings_by_their_length():
    assert msgconv.message_to_dict(String(data='hello'), YamlOptions(no_str=True)) == {
        'data': '<string length: <5>>'}


def test_scalars_bytes_and_numpy_become_plain_python():
    assert msgconv.message_to_dict(Byte(data=b'A')) == {'data': 'A'}
    assert msgconv.message_to_dict(ByteMultiArray(data=[b'a', b'b']))['data'] == ['a', 'b']
    value = msgconv.message_to_dict(Float32(data=0.5))['data']
    assert type(value) is float and value == 0.5
    # float32 array storage rounds; the plain value is that float32 value as a Python float
    stored = msgconv.message_to_dict(Float32MultiArray(data=[0.1]))['data']
    assert type(stored[0]) is float and stored == [float(np.float32(0.1))]
    pixels = msgconv.message_to_dict(Image(data=[1, 2, 255]))['data']
    assert pixels == [1, 2, 255] and all(type(p) is int for p in pixels)
    assert type(msgconv.message_to_dict(UInt8(data=7))['data']) is int


def test_yaml_text_of_a_nested_message_is_block_style_in_field_order():
    pose = Pose(position=Point(x=1.0, y=-2.5, z=0.0), orientation=Quaternion(w=1.0))
    assert msgconv.message_to_yaml(pose) == (
        'position:\n  x: 1.0\n  y: -2.5\n  z: 0.0\n'
        'orientation:\n  x: 0.0\n  y: 0.0\n  z: 0.0\n  w: 1.0\n')
    flow = msgconv.message_to_yaml(Point(x=1.0), YamlOptions(flow_style=True))
    assert yaml.safe_load(flow) == {'x': 1.0, 'y': 0.0, 'z': 0.0} and flow.startswith('{')


def test_truncation_marker_is_quoted_in_yaml():
    text = msgconv.message_to_yaml(Float64MultiArray(data=[1.0, 2.0]), YamlOptions(1))
    assert text.endswith("data:\n- 1.0\n- '...'\n")


joint_states = st.builds(
    lambda names, sec, frame, pos: JointState(
        header=Header(stamp=Time(sec=sec, nanosec=5), frame_id=frame), name=names,
        position=pos),
    st.lists(st.text(max_size=8), max_size=5), st.integers(0, 2**31 - 1),
    st.text(max_size=10), st.lists(finite, max_size=6))


@settings(max_examples=40, deadline=None)
@given(joint_states)
def test_dict_round_trip_rebuilds_the_message(msg):
    rebuilt = msgconv.fill_message(JointState(), msgconv.message_to_dict(msg, FULL))
    assert rebuilt == msg


@settings(max_examples=40, deadline=None)
@given(joint_states)
def test_yaml_round_trip_rebuilds_the_message(msg):
    text = msgconv.message_to_yaml(msg, FULL)
    rebuilt = msgconv.fill_message(JointState(), msgconv.parse_yaml_values(text))
    assert rebuilt == msg


def test_fill_message_coerces_like_ros2cli():
    point = msgconv.fill_message(Point(), {'x': 1, 'y': 2.5})
    assert point.x == 1.0 and type(point.x) is float
    assert msgconv.fill_message(String(), {'data': 5}).data == '5'
    assert msgconv.fill_message(UInt8(), {'data': 3.0}).data == 3
    assert msgconv.fill_message(Byte(), {'data': 65}).data == b'A'
    assert msgconv.fill_message(String(), None) == String()


def test_fill_message_now_and_auto_stamps():
    header = msgconv.fill_message(Header(), {'stamp': 'now', 'frame_id': 'map'})
    assert header.stamp.sec > 1_000_000_000 and header.frame_id == 'map'
    joint = msgconv.fill_message(JointState(), {'header': 'auto'})
    assert joint.header.stamp.sec > 1_000_000_000


@pytest.mark.parametrize(('cls', 'values', 'message'), [
    (String, {'dta': 'x'}, "unknown field 'dta' of std_msgs/msg/String; valid fields: data"),
    (Pose, {'position': {'w': 1}},
     "unknown field 'w' in field 'position' of geometry_msgs/msg/Point; valid fields: x, y, z"),
    (Point, {'x': 'abc'}, "field 'x': expected a number, got 'abc'"),
    (Point, {'x': True}, "field 'x': expected a number, got True"),
    (UInt8, {'data': 300}, "field 'data': 300 is out of range for uint8 (0..255)"),
    (UInt8, {'data': 1.5}, "field 'data': expected an integer, got 1.5"),
    (CameraInfo, {'k': [1.0, 2.0, 3.0]}, "field 'k': expected exactly 9 items, got 3"),
    (CameraInfo, {'d': 1.0}, "field 'd': expected a list, got float 1.0"),
    (JointState, {'position': [1.0, 'x']}, "field 'position[1]': expected a number, got 'x'"),
    (Pose, {'position': 3}, "field 'position': expected a mapping for geometry_msgs/msg/Point, "
                            'got int 3'),
    (ParameterDescriptor, {'read_only': 'yes'},
     "field 'read_only': expected true or false, got 'yes'"),
    (ParameterDescriptor, {'floating_point_range': [{}, {}]},
     "field 'floating_point_range': expected at most 1 items, got 2"),
])
def test_fill_message_errors_name_the_field(cls, values, message):
    with pytest.raises(ValueError) as info:
        msgconv.fill_message(cls(), values)
    assert str(info.value) == message


@pytest.mark.parametrize(('text', 'expected'), [
    ('{data: hi}', {'data': 'hi'}), ('data: hi', {'data': 'hi'}), ('', None), ('{}', {}),
    (None, None),
])
def test_parse_yaml_values(text, expected):
    assert msgconv.parse_yaml_values(text) == expected


def test_parse_yaml_values_errors():
    with pytest.raises(CliError) as info:
        msgconv.parse_yaml_values('{data: [unclosed')
    assert info.value.message.startswith('The passed value is not valid YAML: ')
    assert 'line 1' in info.value.message
    with pytest.raises(CliError) as info:
        msgconv.parse_yaml_values('[1, 2]')
    assert info.value.message == (
        'The passed value needs to be a dictionary in YAML format, got list [1, 2]')


@pytest.mark.parametrize(('name', 'kind', 'expected'), [
    ('std_msgs/String', 'msg', ('std_msgs', 'msg', 'String')),
    ('std_msgs/msg/String', 'msg', ('std_msgs', 'msg', 'String')),
    ('std_srvs/SetBool', 'srv', ('std_srvs', 'srv', 'SetBool')),
])
def test_split_type_name(name, kind, expected):
    assert msgconv.split_type_name(name, kind) == expected


@pytest.mark.parametrize('name', ['String', 'std_msgs/srv/String', 'a/b/c/d', '/String', ''])
def test_split_type_name_rejects(name):
    with pytest.raises(CliError) as info:
        msgconv.split_type_name(name, 'msg')
    assert info.value.message.startswith('The passed message type is invalid')


def test_import_type_errors():
    assert msgconv.import_type('std_srvs/srv/SetBool', 'srv').__name__ == 'SetBool'
    with pytest.raises(CliError, match="no Python module 'no_such_msgs.msg'"):
        msgconv.import_type('no_such_msgs/msg/X')
    with pytest.raises(CliError, match="'std_msgs/msg' has no 'Strin'; it has: .*String"):
        msgconv.import_type('std_msgs/msg/Strin')


def test_check_field_path():
    assert msgconv.check_field_path(Pose, 'position.x') == ['position', 'x']
    assert msgconv.get_field(Pose(position=Point(y=2.0)), ['position', 'y']) == 2.0
    with pytest.raises(CliError) as info:
        msgconv.check_field_path(Pose, 'position.q')
    assert info.value.message == (
        "Invalid field 'position.q': geometry_msgs/msg/Point has no field 'q'; "
        'valid fields: x, y, z')
    with pytest.raises(CliError, match="'position.x' is not a message"):
        msgconv.check_field_path(Pose, 'position.x.y')
    with pytest.raises(CliError, match="Invalid field value '.'"):
        msgconv.check_field_path(Pose, '.')


def test_options_validation():
    with pytest.raises(ValueError, match='truncate_length must be >= 0, got -1'):
        YamlOptions(truncate_length=-1)
    with pytest.raises(TypeError, match='truncate_length must be an int or None, got float'):
        YamlOptions(truncate_length=1.5)


def test_nan_and_inf_survive_yaml():
    text = msgconv.message_to_yaml(Float64MultiArray(data=[math.inf, math.nan]))
    data = yaml.safe_load(text)['data']
    assert data[0] == math.inf and math.isnan(data[1])


@pytest.mark.parametrize('text', ['\x85', 'a\u2028b', 'c\u2029'])
def test_yaml_line_break_characters_survive(text):
    dumped = msgconv.message_to_yaml(String(data=text))
    assert dumped.startswith('data: "')
    assert yaml.safe_load(dumped) == {'data': text}

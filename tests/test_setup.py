"""The set-up's mends of the ROS 2 wheels, and the locks it installs from."""
from __future__ import annotations

import importlib.util
import os
from pathlib import Path
import re
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
WHEELS_MODE = not (os.environ.get('ROS_DISTRO') and
                   Path('/opt/ros', os.environ['ROS_DISTRO']).is_dir())


def load_mend():
    spec = importlib.util.spec_from_file_location('mend', ROOT / 'scripts' / 'mend_ros_wheels.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_mend_rewrites_builder_paths_and_is_idempotent(tmp_path):
    mend = load_mend()
    cmake = tmp_path / 'share' / 'std_msgs' / 'cmake' / 'export_py.cmake'
    cmake.parent.mkdir(parents=True)
    cmake.write_text('INTERFACE_INCLUDE_DIRECTORIES "/opt/python/cp311-cp311/include/python3.11;'
                     '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include"\n')
    parent = tmp_path / 'share' / 'ament_index' / 'resource_index' / 'parent_prefix_path'
    parent.mkdir(parents=True)
    (parent / 'std_msgs').write_text('/opt/python/cp311-cp311')
    untouched = tmp_path / 'share' / 'rcl' / 'cmake' / 'rclConfig.cmake'
    untouched.parent.mkdir(parents=True)
    untouched.write_text('set(x 1)\n')

    changed = mend.mend(tmp_path, '/py/include', '/np/include')
    assert sorted(changed) == sorted([cmake, parent / 'std_msgs'])
    assert cmake.read_text() == 'INTERFACE_INCLUDE_DIRECTORIES "/py/include;/np/include"\n'
    assert (parent / 'std_msgs').read_text() == str(tmp_path)
    assert untouched.read_text() == 'set(x 1)\n'
    assert mend.mend(tmp_path, '/py/include', '/np/include') == []


@pytest.mark.skipif(not WHEELS_MODE, reason='a system ROS 2 is in use: no wheels to mend')
def test_venv_holds_no_wheel_builder_path():
    share = Path(sys.prefix) / 'share'
    offenders = [p for p in share.glob('*/cmake/*.cmake') if '/opt/python/cp3' in p.read_text()]
    assert offenders == []


@pytest.mark.skipif(not WHEELS_MODE, reason='a system ROS 2 is in use')
def test_build_wheels_the_metadata_misses_are_present():
    share = Path(sys.prefix) / 'share'
    for name in ('ament_package', 'ament_cmake_python', 'python_cmake_module',
                 'rosidl_core_generators', 'rosidl_default_generators'):
        assert (share / name).is_dir() or importlib.util.find_spec(name), name


def test_interface_package_was_built_and_imports():
    from apprentice_msgs.msg import ArmCommand
    from apprentice_msgs.srv import TrainModel
    assert ArmCommand().use_z is False
    assert 'option_names' in TrainModel.Request.get_fields_and_field_types()


@pytest.mark.parametrize('lock', sorted((ROOT / 'requirements').glob('lock-*.txt')),
                         ids=lambda p: p.name)
def test_locks_pin_exact_versions(lock):
    lines = [line for line in lock.read_text().splitlines() if line and not line.startswith('#')]
    assert lines
    bad = [line for line in lines if not re.fullmatch(r'[a-z0-9][a-z0-9._-]*==[\w.+!-]+', line)]
    assert bad == []


def test_wheel_lock_names_one_distro_only():
    text = (ROOT / 'requirements' / 'lock-ros-jazzy-wheels.txt').read_text()
    rclpy = re.findall(r'^ros-(?:jazzy-)?rclpy==(\S+)$', text, re.M)
    assert rclpy and all(v.startswith('7.') for v in rclpy)  # rclpy 7.x is Jazzy
    assert not re.search(r'^ros-(humble|kilted|rolling)-', text, re.M)


def _participant_stderr(profile: Path) -> str:
    """Stderr of a process that creates one ROS node with ``profile`` as Fast DDS's default."""
    import subprocess
    env = dict(os.environ, FASTRTPS_DEFAULT_PROFILES_FILE=str(profile),
               FASTDDS_DEFAULT_PROFILES_FILE=str(profile),
               ROS_DOMAIN_ID=str(int(os.environ.get('ROS_DOMAIN_ID') or 74) + 21))
    code = ('import rclpy; rclpy.init(); n = rclpy.create_node("profile_probe"); '
            'n.destroy_node(); rclpy.shutdown()')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout + out.stderr


@pytest.mark.skipif(os.environ.get('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp') !=
                    'rmw_fastrtps_cpp', reason='the profile is for Fast DDS')
def test_the_discovery_profile_is_read_and_valid(tmp_path):
    profile = ROOT / 'src' / 'eye_arm_nodes' / 'config' / 'fastdds_discovery.xml'
    # env.sh points Fast DDS at it unless the user names a profile of their own
    env_sh = (ROOT / 'scripts' / 'env.sh').read_text()
    for var in ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE'):
        assert f'export {var}="${{{var}:-${{_apprentice_profile}}}}"' in env_sh
    assert 'src/eye_arm_nodes/config/fastdds_discovery.xml' in env_sh
    assert 'XMLPARSER' not in _participant_stderr(profile)
    # control: the same profile with one element misnamed is refused by Fast DDS's parser, so
    # the file is really read and a mistake in it would show here
    broken = tmp_path / 'broken.xml'
    broken.write_text(profile.read_text().replace('leaseDuration>', 'leaseDurationX>'))
    assert 'XMLPARSER' in _participant_stderr(broken)

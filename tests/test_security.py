"""Who may talk to the graph (issue 22, item 8): DDS-Security with the Jazzy wheels.

ROS 2 turns DDS-Security on with ``ROS_SECURITY_ENABLE=true``, a keystore
(``ROS_SECURITY_KEYSTORE``) and an enclave; with ``ROS_SECURITY_STRATEGY=Enforce`` a node
that cannot be secured must not start. The Fast DDS of the PyPI wheels is built without its
security plugins (no ``-DSECURITY=ON``), so there is no secured mode in wheel mode: the tests
show that asking for one with a keystore fails closed, with Fast DDS's own message, under
either strategy, instead of running in clear; and that without an enclave in the keystore a
permissive node starts unsecured (rcl's rule) where an enforcing one is refused, which is why
OPERATIONS.md tells users to keep discovery on localhost and to set ``Enforce``. The
keystore's files only have to exist for rcl to hand them to the middleware; their content is
never read here, as the middleware has no plugin to read them.
"""
from __future__ import annotations

import os
from pathlib import Path
import subprocess
import sys

import pytest

from eye_arm_nodes.testing.graph_harness import session_domain

WHEELS_MODE = not (os.environ.get('ROS_DISTRO') and
                   Path('/opt/ros', os.environ['ROS_DISTRO']).is_dir())
pytestmark = [pytest.mark.system,
              pytest.mark.skipif(not WHEELS_MODE, reason='a system ROS 2 may have a secured '
                                 'Fast DDS; this test is about the wheels')]

#: The files rcl looks for in an enclave of the keystore (sros2's layout).
ENCLAVE_FILES = ('identity_ca.cert.pem', 'cert.pem', 'key.pem', 'permissions_ca.cert.pem',
                 'governance.p7s', 'permissions.p7s')

NODE = ('import rclpy\n'
        'rclpy.init()\n'
        'node = rclpy.create_node("security_probe")\n'
        'print("NODE UP", flush=True)\n'
        'node.destroy_node()\n'
        'rclpy.shutdown()\n')


def start_node(tmp_path: Path, keystore_files: bool = True,
               **security: str) -> subprocess.CompletedProcess:
    keystore = tmp_path / 'keystore'
    enclave = keystore / 'enclaves' / 'apprentice'
    if keystore_files:
        enclave.mkdir(parents=True, exist_ok=True)
        for name in ENCLAVE_FILES:
            (enclave / name).write_text('not a certificate\n')
    env = dict(os.environ, ROS_DOMAIN_ID=str(session_domain(24)),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_SECURITY_ENABLE='true',
               ROS_SECURITY_KEYSTORE=str(keystore), ROS_SECURITY_ENCLAVE_OVERRIDE='/apprentice',
               **security)
    return subprocess.run([sys.executable, '-c', NODE], env=env, capture_output=True,
                          text=True, timeout=60)


@pytest.mark.parametrize('strategy', ['Enforce', 'Permissive'])
def test_a_secured_node_is_refused_by_the_wheels_fast_dds(tmp_path, strategy):
    """With the enclave's files present, rcl hands them to Fast DDS, which has no plugin."""
    result = start_node(tmp_path, ROS_SECURITY_STRATEGY=strategy)
    assert result.returncode != 0 and 'NODE UP' not in result.stdout, result.stdout
    assert "This Fast DDS version doesn't have the security libraries" in result.stderr, \
        result.stderr[-2000:]


def test_permissive_without_an_enclave_runs_in_clear_and_enforce_refuses(tmp_path):
    """rcl's own rule: permissive falls back to no security when the enclave is missing."""
    permissive = start_node(tmp_path, keystore_files=False, ROS_SECURITY_STRATEGY='Permissive')
    assert permissive.returncode == 0 and 'NODE UP' in permissive.stdout, \
        permissive.stderr[-2000:]
    enforce = start_node(tmp_path, keystore_files=False, ROS_SECURITY_STRATEGY='Enforce')
    assert enforce.returncode != 0 and 'NODE UP' not in enforce.stdout, enforce.stdout

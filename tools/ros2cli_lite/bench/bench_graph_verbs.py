"""``ros2 topic list`` with and without the warm daemon, measured in the same run.

Starts a small graph of its own (one rclpy node with a publisher, a subscription and a
service) on a domain of its own (``--domain``, default 76), then times ``ros2 topic list
--no-daemon`` (a fresh participant that waits for discovery) and ``ros2 topic list``
against a daemon started and warmed up beforehand, and prints both medians and their
ratio. The daemon and the graph node are stopped at the end. No assertions.

Usage: python tools/ros2cli_lite/bench/bench_graph_verbs.py [--repeat N] [--domain N]
"""

import argparse
import os
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import time

NODE = '''
import rclpy
from std_msgs.msg import String
from std_srvs.srv import SetBool
rclpy.init()
node = rclpy.create_node('bench_graph_node')
pub = node.create_publisher(String, 'bench_chatter', 10)
node.create_subscription(String, 'bench_in', lambda msg: None, 10)
node.create_service(SetBool, 'bench_set', lambda request, response: response)
print('ready', flush=True)
try:
    rclpy.spin(node)
except BaseException:
    pass
'''


def timed(command: list[str], env: dict[str, str], repeat: int) -> tuple[float, str]:
    """Return the median wall time of ``command`` over ``repeat`` runs, and its output."""
    times, out = [], ''
    for _ in range(repeat):
        start = time.perf_counter()
        out = subprocess.run(command, env=env, capture_output=True, text=True,
                             check=False).stdout
        times.append(time.perf_counter() - start)
    return statistics.median(times), out


def main() -> int:
    """Measure and print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=7)
    parser.add_argument('--domain', type=int, default=76)
    args = parser.parse_args()
    ros2 = shutil.which('ros2', path=str(Path(sys.executable).parent)) or shutil.which('ros2')
    if ros2 is None:
        print('no ros2 executable found; install tools/ros2cli_lite first')
        return 1
    env = dict(os.environ, ROS_DOMAIN_ID=str(args.domain), PYTHONUNBUFFERED='1')
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    node = subprocess.Popen([sys.executable, '-c', NODE], env=env, stdout=subprocess.PIPE,
                            text=True)
    try:
        node.stdout.readline()
        subprocess.run([ros2, 'daemon', 'stop'], env=env, capture_output=True, check=False)
        direct, out_direct = timed([ros2, 'topic', 'list', '--no-daemon'], env, args.repeat)
        subprocess.run([ros2, 'daemon', 'start'], env=env, capture_output=True, check=False)
        time.sleep(3.0)                       # let the daemon's discovery settle
        warm, out_warm = timed([ros2, 'topic', 'list'], env, args.repeat)
    finally:
        subprocess.run([ros2, 'daemon', 'stop'], env=env, capture_output=True, check=False)
        node.terminate()
        node.wait(10)
    same = 'same' if out_direct == out_warm else 'DIFFERENT'
    print(f'ros2 topic list, median of {args.repeat} (output {same}):')
    print(f'  --no-daemon (fresh participant): {direct:.3f} s')
    print(f'  warm daemon:                     {warm:.3f} s')
    print(f'  ratio no-daemon / daemon:        {direct / warm:.1f}x')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""Start-up time of the ``ros2`` command against plain-Python baselines measured in this run.

Prints the median wall time of a few ``ros2`` commands that need no DDS, and their ratio to
``python -c pass`` (the interpreter start, including the ROS wheels' re-exec) and to
``python -c 'import rclpy'`` (what an eager import would cost on top). No assertions.

Usage: python tools/ros2cli_lite/bench/bench_startup.py [--repeat N]
"""

import argparse
from pathlib import Path
import shutil
import statistics
import subprocess
import sys
import time


def median_seconds(command: list[str], repeat: int) -> float:
    """Return the median wall time of running ``command`` ``repeat`` times, in seconds."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                       check=False)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    """Measure and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--repeat', type=int, default=7)
    args = parser.parse_args()
    ros2 = shutil.which('ros2', path=str(Path(sys.executable).parent)) or shutil.which('ros2')
    if ros2 is None:
        print('no ros2 executable found; install tools/ros2cli_lite first')
        return 1
    base = median_seconds([sys.executable, '-c', 'pass'], args.repeat)
    eager = median_seconds([sys.executable, '-c', 'import rclpy'], args.repeat)
    print(f'baseline python -c pass      : {base * 1e3:7.1f} ms')
    print(f'baseline python -c import rclpy: {eager * 1e3:7.1f} ms  ({eager / base:.2f}x)')
    for command in (['--help'], ['pkg', 'list'], ['interface', 'show', 'std_msgs/msg/String'],
                    ['topic', 'echo', '--help']):
        t = median_seconds([ros2, *command], args.repeat)
        print(f"ros2 {' '.join(command):28s}: {t * 1e3:7.1f} ms  ({t / base:.2f}x python, "
              f'{t / eager:.2f}x import rclpy)')
    return 0


if __name__ == '__main__':
    sys.exit(main())

"""A small ``ros2`` command written on rclpy for ROS 2 installed from PyPI wheels.

The real ros2cli, launch and rosidl_runtime_py are not published on PyPI. This package
brings the verbs a user of the workspace needs (``run``, ``pkg``, ``topic``, ``service``,
``node``, ``interface``, ``param``) with ros2cli's options, output formats and exit codes.
rclpy is imported lazily, after the command line has been parsed.
"""

__version__ = '0.1.0'

"""The rclpy nodes, one class per file, each a thin adapter over a core.

``camera``, ``master_arm``, ``rtx_driver``, ``eye_arm_neuron``, ``tinman`` and ``recorder``
are the executables (``ros2 run eye_arm_nodes <name>``); ``spin`` starts one in its process,
``params`` declares typed, described and ranged parameters, and ``conversions`` turns
messages into numpy arrays and back.
"""

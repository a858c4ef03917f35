"""ROS-free cores of the nodes: what each node does, testable with plain pytest.

``brain`` (the neuron's models and examples), ``memory`` (atomic files and memory
generations), ``safety`` (the driver's command gate, motion shaping and watchdog),
``tinman`` (TINMAN's behaviour machine, plans and memories), ``camera_backends`` (simulated
and OpenCV cameras), ``sim_clock`` (real-time stepping of the simulation) and ``scenarios``
(the 2D and 3D scenario table). Nothing here imports rclpy.
"""

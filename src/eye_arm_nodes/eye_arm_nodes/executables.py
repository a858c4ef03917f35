"""Entry points of the node executables (``ros2 run eye_arm_nodes <name>``).

Each names its node class as ``'package.module:Class'``, so that
:func:`~eye_arm_nodes.spin.run_node` joins the ROS graph before importing the module with
its numpy, MuJoCo and model code: the process's DDS participant discovers the other
processes meanwhile, and a node that is restarted rejoins sooner. This module imports only
rclpy.
"""
from __future__ import annotations

from eye_arm_nodes.spin import run_node


def camera(args=None) -> None:
    """Run a camera node (:class:`eye_arm_nodes.camera.Camera`)."""
    run_node('eye_arm_nodes.camera:Camera', args)


def master_arm(args=None) -> None:
    """Run the master arm node (:class:`eye_arm_nodes.master_arm.MasterArm`)."""
    run_node('eye_arm_nodes.master_arm:MasterArm', args)


def rtx_driver(args=None) -> None:
    """Run the apprentice RTX driver (:class:`eye_arm_nodes.rtx_driver.RtxDriver`)."""
    run_node('eye_arm_nodes.rtx_driver:RtxDriver', args)


def eye_arm_neuron(args=None) -> None:
    """Run the eye-arm neuron (:class:`eye_arm_nodes.eye_arm_neuron.EyeArmNeuron`)."""
    run_node('eye_arm_nodes.eye_arm_neuron:EyeArmNeuron', args)


def tinman(args=None) -> None:
    """Run the TINMAN behaviour node (:class:`eye_arm_nodes.tinman.Tinman`)."""
    run_node('eye_arm_nodes.tinman:Tinman', args)


def recorder(args=None) -> None:
    """Run the MCAP recorder (:class:`eye_arm_nodes.recorder.Recorder`)."""
    run_node('eye_arm_nodes.recorder:Recorder', args)

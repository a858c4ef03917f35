"""The interfaces' constants name exactly the values the nodes accept (issue 20, item 5).

TINMAN's behaviours and modes are checked in ``test_tinman_behave_action.py``; here the
master's modes and demonstrations, the model kinds and the arms of a training example.
"""
from __future__ import annotations


def constants(cls, prefix):
    return {getattr(cls, name) for name in dir(cls) if name.startswith(prefix)}


def test_master_modes_and_demonstrations():
    from apprentice_msgs.srv import SetBehaviour

    from eye_arm_nodes.nodes import master_arm
    from rtx_sim import poses
    assert constants(SetBehaviour.Request, 'MASTER_') == set(master_arm.MODES)
    assert constants(SetBehaviour.Request, 'DEMO_') == set(poses.DEMOS)


def test_model_kinds_of_the_train_service_and_action():
    from apprentice_msgs.action import Train
    from apprentice_msgs.srv import TrainModel

    from fuzzy_core.eye_arm.base import MODEL_KINDS
    assert constants(TrainModel.Request, 'MODEL_') == set(MODEL_KINDS)
    assert constants(Train.Goal, 'MODEL_') == set(MODEL_KINDS)


def test_arms_of_a_training_example():
    from apprentice_msgs.msg import TrainingExample

    from eye_arm_nodes.cores.scenarios import SCENARIO_NAMES, get_scenario
    from rtx_sim.imitation import MASTER_KINDS
    arms = {'apprentice'} | {get_scenario(name).master_arm for name in SCENARIO_NAMES}
    assert constants(TrainingExample, 'ARM_') == arms
    assert 'human' in MASTER_KINDS

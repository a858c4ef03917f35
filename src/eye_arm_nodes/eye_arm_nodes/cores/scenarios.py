"""The two scenarios of the thesis and what each node needs to know of them."""
from __future__ import annotations

from dataclasses import dataclass

SCENARIO_NAMES = ('2d', '3d')


@dataclass(frozen=True)
class Scenario:
    """Which scene, arms, cameras and neurons a scenario uses."""

    name: str
    scene: str
    master_arm: str          # arm name in the rtx_sim scene
    master_kind: str         # 'human' or 'rtx'
    master_camera: str
    own_camera: str
    joints: tuple[str, ...]  # neurons / normalised command components
    master_second_camera: str = ''   # a second view of the master ('' = none)
    own_second_camera: str = ''      # the same second view of the robot's own arm

    @property
    def n_commands(self) -> int:
        """2 (shoulder, elbow) or 3 (shoulder, elbow, z)."""
        return len(self.joints)


SCENARIOS = {
    '2d': Scenario('2d', 'scene_2d', 'human', 'human', 'human_overhead', 'apprentice_overhead',
                   ('shoulder', 'elbow')),
    # 3D: beyond the thesis' one camera, master_side sees the master's column from the side
    # (eye_arm_nodes EXPERIMENTS.md, experiment 6: two views read z and the shoulder better),
    # and apprentice_side sees the robot's own arm the same way (closed loop and learn in 3D)
    '3d': Scenario('3d', 'scene_3d', 'master', 'rtx', 'master_oblique', 'apprentice_oblique',
                   ('shoulder', 'elbow', 'z'), 'master_side', 'apprentice_side'),
}


def get_scenario(name: str) -> Scenario:
    """Return a scenario by name; ``ValueError`` naming the accepted ones otherwise."""
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(f'unknown scenario {name!r}; accepted: '
                         + ', '.join(SCENARIO_NAMES)) from None

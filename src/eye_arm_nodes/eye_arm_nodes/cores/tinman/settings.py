"""TINMAN's settings, and the node parameters that set them.

:class:`TinmanSettings` is what the machine acts on. :func:`parameters` lists the ``tinman``
node's parameters of the same names (default, description with its unit, range or choices,
whether it may change at run time), so the node declares them in one loop and
:func:`settings_from` turns their values into settings; the parameters in :data:`CHANGEABLE`
set the setting of the same name when a ``ros2 param set`` changes them.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from eye_arm_nodes.cores.tinman.events import FOLLOW_MODES
from eye_arm_nodes.cores.tinman.plans import POSE_PLANS
from fuzzy_core.eye_arm import MODEL_KINDS


@dataclass
class TinmanSettings:
    """TINMAN's settings (the node's parameters of the same names; see the node's docs)."""

    model_kind: str = 'maxmin_mbms'
    train_epochs: int = 3000
    n_poses: int = 97
    n_test: int = 9
    pose_seed: int = 0
    #: the teaching plan of learn and watch (:data:`~eye_arm_nodes.cores.tinman.plans.POSE_PLANS`)
    pose_plan: str = 'thesis'
    auto_train: bool = True
    follow_mode: str = 'open_loop'
    follow_gain: float = 0.5
    settle_tolerance: float = 0.01
    settle_speed: float = 0.03
    settle_time: float = 0.1
    imitation_match_tolerance: float = 0.01
    phase_timeout: float = 15.0
    #: times a teaching pose that made no progress in ``phase_timeout`` is waited for again
    pose_retries: int = 3
    #: neighbours may be killed and restarted: an example unacknowledged in ``phase_timeout``
    #: is sent again, a master's ready that does not come is asked again by a detour
    survive_restarts: bool = False
    live_test_poses: int = 0
    repeat_max: int = 12000
    service_wait: float = 30.0
    #: seconds between repeats of a held command
    command_period: float = 0.1
    #: seconds after an unanswered wake before TINMAN tries it again
    retry_wake_after: float = 5.0



@dataclass(frozen=True)
class Parameter:
    """A node parameter: its name, typed default, description, range or choices."""

    name: str
    default: bool | int | float | str
    description: str
    value_range: tuple[float, float] | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False


#: Parameters changeable at run time that set the machine's setting of the same name
#: (``follow_mode`` too, through :meth:`TinmanMachine.set_follow_mode`, which also remembers it).
CHANGEABLE = ('model_kind', 'train_epochs', 'n_poses', 'n_test', 'pose_seed', 'pose_plan',
              'auto_train',
              'follow_gain', 'settle_tolerance', 'settle_speed', 'settle_time',
              'imitation_match_tolerance', 'phase_timeout', 'pose_retries', 'repeat_max',
              'service_wait', 'live_test_poses', 'survive_restarts')


def parameters(scenario: str) -> tuple[Parameter, ...]:
    """The parameters that set :class:`TinmanSettings`, in the order the node declares them.

    Parameters
    ----------
    scenario : str
        ``2d`` or ``3d``: the default number of teaching poses is the thesis' for it.

    Examples
    --------
    >>> [p.default for p in parameters('3d') if p.name == 'n_poses']
    [175]
    """
    return (
        Parameter('model_kind', 'maxmin_mbms',
                  'Model trained after watch/learn and used to follow.',
                  choices=tuple(MODEL_KINDS)),
        Parameter('train_epochs', 3000, 'Epochs for the classic model (the thesis ran 8000).',
                  (1, 100000)),
        Parameter('n_poses', 97 if scenario == '2d' else 175,
                  'Teaching poses (97 in 2D, 175 in 3D in the thesis).', (2, 10000)),
        Parameter('n_test', 9, 'Teaching poses held out for test.', (0, 9999)),
        Parameter('pose_seed', 0, 'Seed of the teaching poses\' jitter.', (0, 2**31 - 1)),
        Parameter('pose_plan', 'thesis',
                  'Teaching plan of learn/watch: thesis = the thesis\' jittered serpentine in '
                  'joint space; covering = uniform in what the camera sees, the corners of the '
                  'range included; active = each next pose the candidate where an ensemble '
                  'over what the camera sees disagrees most and which is farthest from the '
                  'poses taught. The held-out poses are the same for every plan.',
                  choices=POSE_PLANS),
        Parameter('auto_train', True, 'Train model_kind when learn/watch ends.'),
        Parameter('follow_mode', 'open_loop', 'Follow mode.', choices=FOLLOW_MODES),
        Parameter('follow_gain', 0.5, 'Closed-loop gain on the command difference.',
                  (0.01, 1.0)),
        Parameter('settle_tolerance', 0.01,
                  'Joint error under which a pose is reached (rad, m).', (1e-4, 0.5)),
        Parameter('settle_speed', 0.03, 'Joint speed under which the arm is at rest (rad/s).',
                  (1e-4, 1.0)),
        Parameter('settle_time', 0.1, 'Time at rest before a pose counts as reached (s).',
                  (0.0, 5.0)),
        Parameter('imitation_match_tolerance', 0.01,
                  'Watch: a ready from the master counts for a pose only when the posture it '
                  'copied is this close to the pose (normalised command units; 0.01 = 1.8 '
                  'deg).', (1e-4, 0.2)),
        Parameter('phase_timeout', 15.0, 'Give up a pose step after this long (s).',
                  (0.5, 600.0)),
        Parameter('pose_retries', 3,
                  'Teaching: times a pose step without progress for phase_timeout is given '
                  'again (its command re-sent) before the pose is skipped, so that a slow '
                  'machine delays an example rather than losing it.', (0, 100)),
        Parameter('survive_restarts', False,
                  'Teaching where nodes may be killed and restarted: an example the neuron '
                  'has not acknowledged in phase_timeout is sent again (give the neuron an '
                  'example_journal, which stores an example sent twice once), and a pose '
                  'whose ready from the master does not come in phase_timeout is taken '
                  'again by way of the previous pose (a restarted master copies only a '
                  'posture the arm moves to).'),
        Parameter('live_test_poses', 0,
                  'Live test: poses the master takes; 0 = the held-out poses of the teaching '
                  'plan, N = N poses of a test plan (seed pose_seed + 1).', (0, 10000)),
        Parameter('repeat_max', 12000,
                  'Most commands the repeat buffer keeps (the newest; 10 min at 20 Hz).',
                  (1, 10**7)),
        Parameter('service_wait', 30.0,
                  'How long wake waits for the neuron\'s load service to appear (a restarted '
                  'TINMAN or graph) (s).', (0.0, 600.0)),
        Parameter('command_rate', 10.0, 'Rate at which a held command is repeated (Hz).',
                  (1.0, 100.0), read_only=True),
    )


def settings_from(values: Mapping[str, object]) -> TinmanSettings:
    """The settings the values of :func:`parameters` give (``command_rate`` in Hz).

    Parameters
    ----------
    values : mapping
        Every parameter of :func:`parameters` by name, with its value.

    Examples
    --------
    >>> values = {p.name: p.default for p in parameters('2d')}
    >>> settings = settings_from({**values, 'command_rate': 20.0})
    >>> settings.n_poses, settings.command_period
    (97, 0.05)
    """
    names = {p.name for p in parameters('2d')}
    missing, unknown = sorted(names - set(values)), sorted(set(values) - names)
    if missing or unknown:
        raise ValueError(f'the settings need the values of every TINMAN parameter; missing '
                         f'{missing}, unknown {unknown}; accepted: {", ".join(sorted(names))}')
    kwargs = {name: value for name, value in values.items() if name != 'command_rate'}
    return TinmanSettings(**kwargs, command_period=1.0 / float(values['command_rate']))

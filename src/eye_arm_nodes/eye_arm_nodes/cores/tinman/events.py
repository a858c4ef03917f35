"""What goes in and out of TINMAN's machine: behaviours, services, requests, replies, actions.

The ``tinman`` node turns ROS messages and answers into the machine's events, and each
:class:`Action` the machine returns into a publish, a service call or a log line; the
requests (:class:`Add` ... :class:`MasterMode`) are the service calls TINMAN makes, each
naming its :class:`Service`.
"""
from __future__ import annotations

from dataclasses import dataclass
import enum
from typing import ClassVar

import numpy as np

FOLLOW_MODES = ('open_loop', 'closed_loop')
#: ``learn`` / ``watch`` modes: ``resume`` goes on with a session another behaviour
#: interrupted (the same plan: behaviour, n_poses, n_test, pose_seed, pose_plan), ``anew``
#: starts the plan from its first pose; ``''`` resumes when there is such a session.
TEACH_MODES = ('resume', 'anew')
#: ``test`` modes: ``offline`` scores the stored held-out examples; ``live`` has the master
#: take test poses and scores the apprentice's reading of each, seen live (the listing's
#: human test, Appendix I).
TEST_MODES = ('offline', 'live')


class Behaviour(enum.StrEnum):
    """What TINMAN is doing (the ``behaviour`` of its state)."""

    IDLE = 'idle'
    LEARN = 'learn'
    WATCH = 'watch'
    FOLLOW = 'follow'
    REPEAT = 'repeat'
    TEST = 'test'
    SLEEP = 'sleep'
    WAKE = 'wake'


class Eye(enum.StrEnum):
    """Whose image an eye is: the master's arm or the apprentice's own."""

    MASTER = 'master'
    OWN = 'own'


class Service(enum.StrEnum):
    """The services TINMAN calls (their ROS names in :data:`SERVICE_NAMES`)."""

    ADD = 'add'
    TRAIN = 'train'
    EVALUATE = 'evaluate'
    SAVE = 'save'
    LOAD = 'load'
    HOME = 'home'
    MASTER_MODE = 'master_mode'


#: The ROS name of each service TINMAN calls.
SERVICE_NAMES = {
    Service.ADD: '/eye_arm/add_example', Service.TRAIN: '/eye_arm/train',
    Service.EVALUATE: '/eye_arm/evaluate', Service.SAVE: '/eye_arm/save',
    Service.LOAD: '/eye_arm/load', Service.HOME: '/apprentice/move_home',
    Service.MASTER_MODE: '/master/set_mode',
}


# ---------------------------------------------------------------------------- requests
@dataclass(frozen=True)
class Add:
    """Store a training example: the ``eye`` (as received) with the command ``pose``."""

    SERVICE: ClassVar[Service] = Service.ADD
    pose: np.ndarray
    set: str
    eye: object
    which: Eye


@dataclass(frozen=True)
class Train:
    """Train ``model_kind`` (``epochs`` for the classic model, else None)."""

    SERVICE: ClassVar[Service] = Service.TRAIN
    model_kind: str
    epochs: float | None = None


@dataclass(frozen=True)
class Evaluate:
    """Score the active model on a stored set."""

    SERVICE: ClassVar[Service] = Service.EVALUATE
    set: str = 'test'


@dataclass(frozen=True)
class Save:
    """Have the neuron write its memories into the directory ``path``."""

    SERVICE: ClassVar[Service] = Service.SAVE
    path: str


@dataclass(frozen=True)
class Load:
    """Have the neuron read its memories from the directory ``path``."""

    SERVICE: ClassVar[Service] = Service.LOAD
    path: str


@dataclass(frozen=True)
class Home:
    """Move the apprentice to a named pose."""

    SERVICE: ClassVar[Service] = Service.HOME
    pose: str = 'home'


@dataclass(frozen=True)
class MasterMode:
    """Switch the master's mode."""

    SERVICE: ClassVar[Service] = Service.MASTER_MODE
    behaviour: str


Request = Add | Train | Evaluate | Save | Load | Home | MasterMode


@dataclass(frozen=True)
class Reply:
    """A service's answer, the fields TINMAN reads (those a service lacks keep defaults)."""

    success: bool
    message: str = ''
    n_train: int = 0
    n_test: int = 0
    epochs: int = 0
    joints: tuple[str, ...] = ()
    rmse_si: tuple[float, ...] = ()
    previous: str = ''

    @classmethod
    def of(cls, response: object) -> Reply | None:
        """The fields TINMAN reads of a service response (any object with ``success``).

        Parameters
        ----------
        response : object or None
            A service's response; None for no answer (None is returned).

        Examples
        --------
        >>> from types import SimpleNamespace
        >>> Reply.of(SimpleNamespace(success=True, n_train=3, rmse_si=[0.5]))
        Reply(success=True, message='', n_train=3, n_test=0, epochs=0, joints=(), \
rmse_si=(0.5,), previous='')
        """
        if response is None:
            return None
        return cls(success=bool(response.success),
                   message=str(getattr(response, 'message', '')),
                   n_train=int(getattr(response, 'n_train', 0)),
                   n_test=int(getattr(response, 'n_test', 0)),
                   epochs=int(getattr(response, 'epochs', 0)),
                   joints=tuple(getattr(response, 'joints', ())),
                   rmse_si=tuple(getattr(response, 'rmse_si', ())),
                   previous=str(getattr(response, 'previous', '')))


# ---------------------------------------------------------------------------- actions
@dataclass(frozen=True)
class Command:
    """Publish a normalised command to the apprentice."""

    values: np.ndarray


@dataclass(frozen=True)
class MasterCommand:
    """Publish a normalised command to the master (a live test teleoperates it)."""

    values: np.ndarray


@dataclass(frozen=True)
class Call:
    """Call a service; its answer comes back as :meth:`TinmanMachine.reply` of ``call_id``."""

    call_id: int
    request: Request


@dataclass(frozen=True)
class Log:
    """Write a log line (a warning when ``warn``)."""

    text: str
    warn: bool = False


@dataclass(frozen=True)
class PublishState:
    """Publish TINMAN's state now (:meth:`TinmanMachine.snapshot`)."""


@dataclass(frozen=True)
class FollowModeChosen:
    """A behaviour request or a memory chose a follow mode: the parameter should say it."""

    mode: str


@dataclass(frozen=True)
class SettingChosen:
    """A goal set a setting (``n_poses``): the node's parameter of that name should say it."""

    name: str
    value: bool | int | float | str


Action = Command | MasterCommand | Call | Log | PublishState | FollowModeChosen | SettingChosen


@dataclass(frozen=True)
class Answer:
    """The answer to a behaviour or memory request."""

    success: bool
    message: str
    previous: str
    actions: list[Action]


@dataclass(frozen=True)
class Snapshot:
    """What TINMAN's state message says."""

    behaviour: str
    scenario: str
    follow_mode: str
    model_kind: str
    age: int
    epoch: int
    n_train: int
    n_test: int
    n_repeat: int
    progress: float
    status: str


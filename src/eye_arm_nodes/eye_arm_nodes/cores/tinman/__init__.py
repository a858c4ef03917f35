"""TINMAN without ROS: its behaviours as a state machine, its plans, its memories.

TINMAN (thesis Appendix I) learns eye-arm coordination by associating the images it sees
with the commands it gives its own arm, then imitates a master arm and repeats what it did.
:class:`TinmanMachine` takes events with explicit times and returns actions; the ``tinman``
node only translates them to and from ROS. One module per concern:

``events``
    behaviours, services, the requests TINMAN makes, replies, actions, answers, snapshots;
``settings``
    :class:`TinmanSettings` and the node parameters that set them;
``tasks``
    each behaviour's phases and the work it keeps while it runs;
``plans``
    the teaching and live-test poses, when an arm rests, the errors of readings;
``memories``
    TINMAN's own memory file and its repeat buffer;
``base``
    the machine's state and the helpers its behaviours act through;
``teach``, ``follow``, ``evaluate``, ``sleep_wake``
    the phases of learn and watch, follow and repeat, test (offline, live), sleep and wake;
``goals``
    a behaviour run as a goal (the Behave action): its feedback, cancel and result;
``machine``
    :class:`TinmanMachine`: the events in, the behaviour switched, the tick dispatched.
"""
from eye_arm_nodes.cores.tinman.evaluate import RESTORABLE_MASTER_MODES
from eye_arm_nodes.cores.tinman.events import (
    FOLLOW_MODES,
    SERVICE_NAMES,
    TEACH_MODES,
    TEST_MODES,
    Action,
    Add,
    Answer,
    Behaviour,
    Call,
    Command,
    Evaluate,
    Eye,
    FollowModeChosen,
    Home,
    Load,
    Log,
    MasterCommand,
    MasterMode,
    PublishState,
    Reply,
    Request,
    Save,
    Service,
    SettingChosen,
    Snapshot,
    Train,
)
from eye_arm_nodes.cores.tinman.follow import closed_loop_command
from eye_arm_nodes.cores.tinman.goals import (
    ABORTED,
    CANCELED,
    GOAL_BEHAVIOURS,
    MIN_GOAL_POSES,
    PHASES,
    SUCCEEDED,
    GoalFeedback,
    GoalResult,
)
from eye_arm_nodes.cores.tinman.machine import TinmanMachine
from eye_arm_nodes.cores.tinman.memories import (
    REPEAT_FILE,
    TINMAN_FILE,
    RepeatBuffer,
    TinmanMemory,
)
from eye_arm_nodes.cores.tinman.plans import (
    SI_SPANS,
    arm_settled,
    live_test_poses,
    reading_errors,
    split_poses,
)
from eye_arm_nodes.cores.tinman.settings import (
    CHANGEABLE,
    Parameter,
    TinmanSettings,
    parameters,
    settings_from,
)
from eye_arm_nodes.cores.tinman.tasks import (
    LivePhase,
    LiveTestTask,
    Pending,
    RepeatTask,
    SleepPhase,
    SleepTask,
    TeachPhase,
    TeachTask,
    TestPhase,
    TestTask,
    WakePhase,
    WakeTask,
)

__all__ = [
    'ABORTED',
    'CANCELED',
    'CHANGEABLE',
    'GOAL_BEHAVIOURS',
    'MIN_GOAL_POSES',
    'PHASES',
    'SUCCEEDED',
    'FOLLOW_MODES',
    'TEACH_MODES',
    'REPEAT_FILE',
    'RESTORABLE_MASTER_MODES',
    'SERVICE_NAMES',
    'SI_SPANS',
    'TEST_MODES',
    'TINMAN_FILE',
    'Action',
    'Add',
    'Answer',
    'Behaviour',
    'Call',
    'Command',
    'Evaluate',
    'Eye',
    'FollowModeChosen',
    'GoalFeedback',
    'GoalResult',
    'Home',
    'LivePhase',
    'LiveTestTask',
    'Load',
    'Log',
    'MasterCommand',
    'MasterMode',
    'Parameter',
    'Pending',
    'PublishState',
    'RepeatBuffer',
    'RepeatTask',
    'Reply',
    'Request',
    'Save',
    'Service',
    'SettingChosen',
    'SleepPhase',
    'SleepTask',
    'Snapshot',
    'TeachPhase',
    'TeachTask',
    'TestPhase',
    'TestTask',
    'TinmanMachine',
    'TinmanMemory',
    'TinmanSettings',
    'Train',
    'WakePhase',
    'WakeTask',
    'arm_settled',
    'closed_loop_command',
    'live_test_poses',
    'parameters',
    'reading_errors',
    'settings_from',
    'split_poses',
]

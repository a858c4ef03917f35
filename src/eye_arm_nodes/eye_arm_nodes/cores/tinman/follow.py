"""``follow`` and ``repeat``: imitate the master live, then replay what was followed.

``follow`` turns each reading of the master's image into a command at once: open-loop (the
reading, kept inside the safe envelope) or closed-loop (:func:`closed_loop_command`, the
thesis' two-camera follow); every command goes into the repeat buffer, which ``repeat``
replays in its timing.

``repeat`` first brings the arm to the buffer's first command and waits until it rests
there (as a pose of teaching is reached: ``settle_tolerance``, ``settle_speed``,
``settle_time``), then replays: the follow began from where the arm was then, and a replay
started from wherever the follow ended would spend its first moments travelling instead of
reproducing. The replay's start is said in the status (``repeat: replaying ...``) and
published at once, so that a recording knows when the replayed time began.
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.brain import counted
from eye_arm_nodes.cores.tinman.base import MachineBase
from eye_arm_nodes.cores.tinman.plans import arm_settled
from eye_arm_nodes.cores.tinman.tasks import RepeatTask
from rtx_sim import commands

#: The status that says a repeat's replay (its timed part) began.
REPLAYING = 'repeat: replaying'


def closed_loop_command(current: np.ndarray, master_pred: np.ndarray, own_pred: np.ndarray,
                        gain: float, envelope: np.ndarray) -> np.ndarray:
    """Visual servoing step of TINMAN's two-camera follow (Appendix I, behaviour 'f').

    The robot moves by the difference between the model's command for the master's image
    and the model's command for its own arm's image: ``c + gain * (m - o)``, kept inside the
    safe envelope. The model's own errors cancel where both arms look alike.

    ``c`` is the posture the own image showed (its stamp's joint state), so that ``c`` and
    ``o`` describe the same moment: then ``c_next = (1 - gain) c + gain (m + c - o)`` is a
    first-order lag towards the master's posture that stays stable whatever the delay of
    the own image (for 0 < gain < 2). Stepping from the last command sent instead
    integrates the difference, and with the delay of a camera frame and of the arm it
    oscillates (in 3D, with two views of each arm: +-40 deg at 0.5 Hz); it is the fallback
    when the posture at the image's stamp is not known.
    """
    step = np.asarray(current) + gain * (np.asarray(master_pred) - np.asarray(own_pred))
    return np.clip(step, envelope[:, 0], envelope[:, 1])


class FollowBehaviour(MachineBase):
    """A step of ``follow`` and the ticks of ``repeat``."""

    #: the repeat task whose replay has begun (its ``t0`` then says when)
    _replaying: RepeatTask | None = None
    #: since when the arm rests at the first command, before a replay
    _start_still: float | None = None

    def _follow_step(self, now: float, master: np.ndarray) -> None:
        """Follow the model's reading ``master`` of the master's image with a command."""
        env = self.envelope
        mode = self.settings.follow_mode
        shown = None if self._own_stamp is None else self.posture_at(self._own_stamp)
        base = self.current_cmd if shown is None else shown[:len(master)]
        if mode == 'closed_loop' and self._own_pred is not None and base is not None:
            cmd = closed_loop_command(base, master, self._own_pred,
                                      self.settings.follow_gain, env)
        else:
            cmd = np.clip(master, env[:, 0], env[:, 1])
            if mode == 'closed_loop' and now - self._follow_since > 1.0:  # not its first frames
                mode = 'open_loop: no own_command'   # e.g. two master views, one own view
                self._warn_every('open-loop', 10.0, now,
                                 'closed_loop follow without an own_command from the neuron (it '
                                 'gives none when the own camera\'s eye does not fit the model): '
                                 'following open-loop')
        self._send(now, cmd)
        self.repeat.append(now, cmd)
        self.repeat.trim(self.settings.repeat_max)   # a long follow keeps its newest commands
        self.status = f'following ({mode}), {counted(len(self.repeat), "command")}'

    def _tick_repeat(self, now: float, task: RepeatTask) -> None:
        if self._replaying is not task and not self._repeat_from_start(now, task):
            return
        cmd = self.repeat.command_at(now - task.t0)
        if cmd is None:
            self._log(f'repeat done ({counted(len(self.repeat), "command")})')
            self._end()
            return
        self.progress = (now - task.t0) / max(self.repeat.arrays()[0][-1], 1e-9)
        if self.current_cmd is None or not np.array_equal(cmd, self.current_cmd):
            self._send(now, cmd)

    def _repeat_from_start(self, now: float, task: RepeatTask) -> bool:
        """Bring the arm to the first command; True (and ``task.t0`` = now) once it rests.

        Until then ``task.t0`` is when the repeat was asked for. Without the arm's posture
        (no joint states) the replay begins at once; an arm that has not come to rest at the
        first command within ``phase_timeout`` is replayed from where it is, with a warning.
        """
        s = self.settings
        first = self.repeat.arrays()[1][0]
        if self.current_cmd is None or not np.array_equal(self.current_cmd, first):
            self._send(now, first)
            self._start_still = None
            self._log(f'repeat: moving to the first of {counted(len(self.repeat), "command")}')
        reached = self._q is None
        if not reached and len(self._q) != len(first):
            raise ValueError(f'the apprentice\'s posture has {len(self._q)} joints, the '
                             f'repeat\'s commands {len(first)}')
        if not reached:
            qd = self._qd if len(self._qd) == len(self._q) else np.zeros(0)
            if arm_settled(self._q, commands.to_joint('rtx', first), qd, s.settle_tolerance,
                           s.settle_speed):
                self._start_still = self._start_still if self._start_still is not None \
                    else now
                reached = now - self._start_still >= s.settle_time
            else:
                self._start_still = None
        if not reached and now - task.t0 > s.phase_timeout:
            self._log(f'repeat: the arm did not come to rest at the first command within '
                      f'{s.phase_timeout:g} s; replaying from where it is', warn=True)
            reached = True
        if not reached:
            return False
        task.t0, self._replaying, self._start_still = now, task, None
        duration = self.repeat.arrays()[0][-1]
        self._log(f'{REPLAYING} {counted(len(self.repeat), "command")} ({duration:.1f} s)')
        self._state_changed = True    # published at once: the replayed time begins now
        return True

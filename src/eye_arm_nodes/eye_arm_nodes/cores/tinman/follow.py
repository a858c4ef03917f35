"""``follow`` and ``repeat``: imitate the master live, then replay what was followed.

``follow`` turns each reading of the master's image into a command at once: open-loop (the
reading, kept inside the safe envelope) or closed-loop (:func:`closed_loop_command`, the
thesis' two-camera follow); every command goes into the repeat buffer, which ``repeat``
replays in its timing.
"""
from __future__ import annotations

import numpy as np

from eye_arm_nodes.cores.brain import counted
from eye_arm_nodes.cores.tinman.base import MachineBase
from eye_arm_nodes.cores.tinman.tasks import RepeatTask


def closed_loop_command(current: np.ndarray, master_pred: np.ndarray, own_pred: np.ndarray,
                        gain: float, envelope: np.ndarray) -> np.ndarray:
    """Visual servoing step of TINMAN's two-camera follow (Appendix I, behaviour 'f').

    The robot moves by the difference between the model's command for the master's image
    and the model's command for its own arm's image: ``c + gain * (m - o)``, kept inside the
    safe envelope. The model's own errors cancel where both arms look alike.
    """
    step = np.asarray(current) + gain * (np.asarray(master_pred) - np.asarray(own_pred))
    return np.clip(step, envelope[:, 0], envelope[:, 1])


class FollowBehaviour(MachineBase):
    """A step of ``follow`` and the ticks of ``repeat``."""

    def _follow_step(self, now: float, master: np.ndarray) -> None:
        """Follow the model's reading ``master`` of the master's image with a command."""
        env = self.envelope
        mode = self.settings.follow_mode
        if mode == 'closed_loop' and self._own_pred is not None \
                and self.current_cmd is not None:
            cmd = closed_loop_command(self.current_cmd, master, self._own_pred,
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
        cmd = self.repeat.command_at(now - task.t0)
        if cmd is None:
            self._log(f'repeat done ({counted(len(self.repeat), "command")})')
            self._end()
            return
        self.progress = (now - task.t0) / max(self.repeat.arrays()[0][-1], 1e-9)
        if self.current_cmd is None or not np.array_equal(cmd, self.current_cmd):
            self._send(now, cmd)

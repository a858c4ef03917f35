"""``sleep`` and ``wake``: TINMAN's memories saved as a new generation, and loaded again.

``sleep`` moves the arm home, has the neuron save its memories into a staging directory,
writes TINMAN's own files beside them and commits the generation (age + 1); ``wake`` tries
the generations on disk, newest first, reading TINMAN's files before asking the neuron to
load. A wake the neuron does not answer is remembered, and tried again later.
"""
from __future__ import annotations

from pathlib import Path

from eye_arm_nodes.cores.tinman.base import MachineBase, message_of
from eye_arm_nodes.cores.tinman.events import Behaviour, Home, Load, Log, Save, Service
from eye_arm_nodes.cores.tinman.memories import (
    REPEAT_FILE,
    TINMAN_FILE,
    RepeatBuffer,
    TinmanMemory,
)
from eye_arm_nodes.cores.tinman.tasks import SleepPhase, SleepTask, WakePhase, WakeTask


class SleepWakeBehaviour(MachineBase):
    """The ticks of ``sleep`` and ``wake``, and their clean-up when one fails."""

    def _stop(self, now: float) -> None:
        """A failed wake is remembered as unanswered; a failed sleep drops its staging."""
        if self.behaviour is Behaviour.WAKE:
            self._wake_unanswered(now)
        self._abort_staging()
        super()._stop(now)

    def _abort_staging(self) -> None:
        task = self.task
        if isinstance(task, SleepTask) and task.staging is not None and self.store:
            self.store.abort(task.staging)
            task.staging = None

    def _tick_sleep(self, now: float, task: SleepTask) -> None:
        phase = task.phase
        if phase is SleepPhase.HOME:
            task.pending = self._call(now, Home('home'))
            task.phase = SleepPhase.HOMING
        elif phase is SleepPhase.HOMING:
            if task.pending.answered:
                self.current_cmd = None
                task.phase = SleepPhase.SAVE
            else:
                self._waited_too_long(now, task.pending, 'move_home')
        elif phase is SleepPhase.SAVE:
            task.staging = self.store.begin()
            task.pending = self._call(now, Save(path=str(task.staging)))
            task.phase = SleepPhase.SAVING
        elif phase is SleepPhase.SAVING and not task.pending.answered:
            self._waited_too_long(now, task.pending, 'the neuron\'s save')
        elif phase is SleepPhase.SAVING:
            result = task.pending.reply
            if result is None or not result.success:
                self._abort_staging()
                self._log(f'sleep: the neuron could not save: {message_of(result)}; memories '
                          'unchanged', warn=True)
                self._end()
                return
            memory = TinmanMemory(**{**self.memory.__dict__, 'age': self.memory.age + 1})
            memory.save(task.staging / TINMAN_FILE)
            self.repeat.save(task.staging / REPEAT_FILE)
            path = self.store.commit(task.staging)
            task.staging = None
            self.memory = memory
            self._log(f'asleep: memories saved in {path.name}, age {memory.age}')
            task.phase = SleepPhase.ASLEEP

    def _wake_unanswered(self, now: float) -> None:
        """A wake ends because the neuron did not answer: remember what stays unloaded."""
        path = self.task.path if isinstance(self.task, WakeTask) else None
        if path is None and self.store is not None:
            candidates = self.store.candidates()[0]
            path = candidates[0] if candidates else None
        if path is not None:
            self.unloaded, self._unloaded_at = Path(path).name, now
            self._taught_since = False

    def _retry_wake(self, now: float) -> None:
        """Idle after an unanswered wake: wake again once the neuron's load is there."""
        if self._taught_since or now - self._unloaded_at < self.settings.retry_wake_after:
            return
        if self.available(Service.LOAD):
            self._log(f'the neuron\'s load service is there: waking again for '
                      f'{self.unloaded}')
            self._start(now, Behaviour.WAKE)

    def _tick_wake(self, now: float, task: WakeTask) -> None:
        """Load the newest generation that loads completely (CURRENT, then older ones)."""
        s = self.settings
        if task.phase is WakePhase.LOAD:
            if task.started is None:
                task.started = now
            if not self.available(Service.LOAD) and now - task.started < s.service_wait:
                self.status = 'waking up: waiting for the neuron'
                return   # just started, or the neuron restarts: discovery takes a moment
            if task.candidates is None:
                task.candidates, problems = self.store.candidates()
                for problem in problems:
                    self._log(f'wake: {problem}; trying the generations on disk', warn=True)
                if not task.candidates:
                    self.unloaded = None
                    self._log('wake: no memories yet; starting newborn (age 0)'
                              if not problems else
                              'wake refused: no generation on disk; keeping the present '
                              'memories', warn=bool(problems))
                    self._end()
                    return
            if not task.candidates:
                self.unloaded = None
                self._log('wake refused: no generation loads completely; keeping the '
                          'present memories', warn=True)
                self._end()
                return
            current = task.candidates.pop(0)
            try:  # read our own files first: refuse before touching the neuron
                task.memory = TinmanMemory.load(current / TINMAN_FILE)
                task.repeat = RepeatBuffer.load(current / REPEAT_FILE)
            except ValueError as exc:
                self._log(f'wake refused {current.name}: {exc}', warn=True)
                return  # the next tick tries the previous generation
            task.pending = self._call(now, Load(path=str(current)))
            task.phase, task.path, task.asked = WakePhase.LOADING, current, []
        elif not task.pending.answered:
            # a neuron that has just (re)started may miss a request: ask again, each time
            # waiting twice as long (a busy neuron answers every ask in turn, and each one
            # loads again); the first answer to any ask counts (reply)
            wait = s.phase_timeout * 2 ** len(task.asked)
            if now - task.pending.since <= wait:
                return
            if now - task.started < s.service_wait:
                self._out.append(Log(
                    f'wake: no answer to the neuron\'s load in {wait:.0f} s; asking again',
                    warn=True))
                task.asked.append(task.pending)
                task.pending = self._call(now, Load(path=str(task.path)))
            else:
                self._log(f'wake: no answer to the neuron\'s load in {wait:.0f} s; memories '
                          'unchanged', warn=True)
                self._stop(now)
        else:
            result = task.pending.reply
            if result is not None and result.success:
                self.memory, self.repeat = task.memory, task.repeat
                self._choose_follow_mode(self.memory.follow_mode)
                self.counts = (result.n_train, result.n_test)
                self.unloaded = None
                self._log(f'awake with memories of {task.path.name}: age '
                          f'{self.memory.age}, {result.n_train}+{result.n_test} examples, '
                          f'{len(self.repeat)} commands to repeat')
                self._end()
            else:
                self._log(f'wake refused {task.path.name} by the neuron: {message_of(result)}',
                          warn=True)
                task.phase = WakePhase.LOAD  # the next tick tries the previous generation

//! The task scheduler: a deterministic model of V+'s (V+ Language User's Guide, "Task
//! Scheduling", Table 2-4).
//!
//! V+ divides its 16-ms major cycle into 16 one-millisecond time slices; in each slice every
//! task has a priority, and the highest-priority task that is ready runs until it waits or
//! the slice ends; tasks of equal priority take turns (round robin, the least recently run
//! first); a task with priority 0 in a slice runs there only when no other is ready, and then
//! by its priority in the next slice where it has one.
//!
//! RPL runs the tasks on the control period instead of a wall clock. A period of `dt` seconds
//! holds `round(dt / 1 ms)` slices (at least one), numbered by the simulated milliseconds
//! modulo 16. In each slice the ready task first in the order above runs until it waits (then
//! it has yielded until the period ends) or until it has run [`SLICE_INSTRUCTIONS`]
//! instructions (then the next task of the slice runs, and it may run again in a later slice
//! of the period); statements still take no simulated time. When no task is ready in the
//! last slice, the period ends: the controller ticks once, and every task is ready again.
//! Nothing here depends on the wall clock or on hashing, so a run is the same every time.

use crate::interp::engine::{Engine, Finish, RunState, StepOutcome, TASK_COUNT};
use crate::interp::host::Host;

/// Instructions a task may run in one time slice before the next ready task's turn.
pub const SLICE_INSTRUCTIONS: u32 = 1000;

/// The default priorities of user tasks in the 16 time slices (V+ Language User's Guide,
/// Table 2-4): tasks 0 to 6, then the row shared by tasks 7 to 27.
const DEFAULT_PRIORITIES: [[i8; 16]; 8] = [
    [20, 20, 20, 20, 20, 20, 20, 20, 20, 10, 10, 10, 10, 0, 0, 0],
    [19, 19, 21, 21, 19, 19, 21, 21, 19, 9, 11, 11, 9, 0, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 20, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 15, 0, 0],
    [15, 15, 15, 15, 15, 15, 15, 15, 15, 5, 5, 5, 5, 0, 0, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 20, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 15, 0],
    [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 5, 0, 0],
];

/// The default priority of `task` in time slice `slice` (0..15).
pub fn default_priority(task: usize, slice: usize) -> i8 {
    DEFAULT_PRIORITIES[task.min(7)][slice % 16]
}

/// The order key of `task` in `slice`: sooner is better. A task with a priority in the slice
/// comes first (higher first); one with 0 there comes after, by its priority in the next slice
/// where it has one.
fn order_key(task: usize, slice: usize) -> (usize, i8) {
    for distance in 0..16 {
        let priority = default_priority(task, slice + distance);
        if priority > 0 {
            return (distance, -priority);
        }
    }
    (16, 0)
}

/// The scheduler's state (the tasks' own is in `TaskInfo`).
#[derive(Debug, Default)]
pub(crate) struct Scheduler {
    /// More than one task has been started: the scheduler owns the clock.
    pub active: bool,
    /// The time slice within the current period (0-based).
    pub slice: usize,
    /// Counts task turns, for round robin.
    pub counter: u64,
    /// Set by a waiting task in place of a tick: the source line it waits at.
    pub yield_request: Option<u32>,
    /// Read by the running task's wait: it is the task's first step after a tick.
    pub after_tick: bool,
}

impl Engine {
    /// The slices of a control period.
    fn slices_per_period(&self) -> usize {
        ((self.controller.dt() * 1000.0).round() as usize).max(1)
    }

    /// The V+ time slice (0..15) that slice `index` of the current period is.
    fn vplus_slice(&self, index: usize) -> usize {
        let millisecond = (self.controller.ticks() as f64 * self.controller.dt() * 1000.0 + 1e-6)
            .floor() as usize;
        (millisecond + index) % 16
    }

    /// One step while several tasks run: one instruction (or one wait check) of the task the
    /// scheduler picks, or the end of the control period (one controller tick).
    pub(crate) fn schedule_step(&mut self, host: &mut dyn Host) -> StepOutcome {
        loop {
            let Some(task) = self.pick_task() else {
                if self.scheduler.slice + 1 < self.slices_per_period() {
                    self.scheduler.slice += 1;
                    for slot in &mut self.tasks {
                        slot.info.out_of_slice = false;
                        slot.info.used = 0;
                    }
                    continue;
                }
                return self.end_period();
            };
            self.switch_task(task);
            self.scheduler.after_tick = std::mem::take(&mut self.tasks[task].info.after_tick);
            self.scheduler.yield_request = None;
            let outcome = self.step_task(host);
            self.scheduler.after_tick = false;
            self.scheduler.counter += 1;
            let info = &mut self.tasks[task].info;
            info.last_run = self.scheduler.counter;
            if let Some(line) = self.scheduler.yield_request.take() {
                info.yielded = true;
                info.yield_line = line;
            } else {
                info.used += 1;
                if info.used >= SLICE_INSTRUCTIONS {
                    info.out_of_slice = true;
                }
            }
            return match outcome {
                StepOutcome::Finished(finish) => self.task_finished(task, finish),
                StepOutcome::Error(err) => {
                    self.stop_other_tasks();
                    StepOutcome::Error(err)
                }
                other => other,
            };
        }
    }

    /// The ready task first in the current slice's order, if any.
    fn pick_task(&self) -> Option<usize> {
        let slice = self.vplus_slice(self.scheduler.slice);
        (0..TASK_COUNT)
            .filter(|&task| {
                let info = &self.tasks[task].info;
                matches!(self.task_run_state(task), RunState::Running)
                    && !info.yielded
                    && !info.out_of_slice
            })
            .min_by_key(|&task| (order_key(task, slice), self.tasks[task].info.last_run, task))
    }

    /// Every ready task has waited or used its share: the controller ticks once.
    fn end_period(&mut self) -> StepOutcome {
        let line = self
            .robot_owner
            .map(|owner| self.tasks[owner].info.yield_line)
            .unwrap_or(0);
        self.controller.tick(line);
        self.scheduler.slice = 0;
        for slot in &mut self.tasks {
            let info = &mut slot.info;
            info.after_tick = std::mem::take(&mut info.yielded);
            info.out_of_slice = false;
            info.used = 0;
        }
        if !(0..TASK_COUNT).any(|task| matches!(self.task_run_state(task), RunState::Running)) {
            // Every task left is paused: the whole run is.
            let paused = (0..TASK_COUNT).find(|&task| self.task_is_live(task));
            if let Some(task) = paused {
                self.switch_task(task);
                return StepOutcome::Paused {
                    line: self.current_line().unwrap_or(0),
                };
            }
        }
        StepOutcome::Waiting { line }
    }

    /// After `task`'s program ended: its next cycle, or the end of the task; the end of the
    /// run when no task is left.
    fn task_finished(&mut self, task: usize, finish: Finish) -> StepOutcome {
        if self.start_next_cycle(task, finish) {
            return StepOutcome::Ran { line: 0 };
        }
        if task != 0 && self.robot_owner == Some(task) {
            // A task other than 0 that ends lets the robot go (task 0 keeps it, as the
            // monitor's own task).
            self.robot_owner = None;
        }
        if (0..TASK_COUNT).any(|other| self.task_is_live(other)) {
            return StepOutcome::Ran { line: 0 };
        }
        // The run is over: task 0's state is the engine's again.
        self.scheduler.active = false;
        self.switch_task(0);
        let finish = match &self.state {
            RunState::Finished(finish) => *finish,
            _ => finish,
        };
        StepOutcome::Finished(finish)
    }

    /// One task failed: the others stop where they are (the run ends; see `docs/decisions.md`).
    fn stop_other_tasks(&mut self) {
        for task in 0..TASK_COUNT {
            if task != self.current_task && self.task_is_live(task) {
                let parked = &mut self.tasks[task].parked;
                parked.frames.clear();
                parked.wait = None;
                parked.state = RunState::Finished(Finish::Aborted);
            }
        }
        self.scheduler.active = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_order_follows_table_2_4() {
        // Slice 0: task 0 (20) before 1 (19) before 4 (15); tasks 2, 3, 5, 6 and 7.. have no
        // priority there and come after, by the next slice where they have one.
        let order = |slice: usize| {
            let mut tasks: Vec<usize> = (0..10).collect();
            tasks.sort_by_key(|&task| (order_key(task, slice), task));
            tasks
        };
        assert_eq!(order(0)[..3], [0, 1, 4]);
        // Slice 2: task 1 (21) first.
        assert_eq!(order(2)[..3], [1, 0, 4]);
        // Slice 13: task 2 (20), then 3 (15), then 7.. (5).
        assert_eq!(order(13)[..3], [2, 3, 7]);
        // Slice 15: nobody has a priority; slice 0's order (task 0 first) decides.
        assert_eq!(order(15)[0], 0);
    }
}

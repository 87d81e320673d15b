//! Program tasks (V+ Language User's Guide, "Scheduling of Program Execution Tasks"): up to
//! [`TASK_COUNT`] programs run at once, each in its own task with its own call stack, waits,
//! reactions and error trap; globals, the robot, signals, timers and the clock are shared.
//!
//! The engine's fields hold the state of one task, the current one ([`Engine::current_task`]);
//! the others' are parked in [`Engine::tasks`]. Switching tasks swaps the two ([`TaskState`]
//! lists the fields), so every statement runs against the engine's fields as before.
//! `scheduler.rs` decides which task runs; `statements.rs` has EXECUTE, ABORT, KILL, the events,
//! ATTACH and DETACH, and the TASK, STATUS, GET.EVENT and PRIORITY functions.
//!
//! While one task runs alone (no other has been started), the engine steps it exactly as a
//! single program: its waits tick the controller themselves. Once another task runs, the
//! scheduler owns the clock: a task that waits yields for the rest of the control period, and
//! the period ends (the controller ticks) when every task has yielded or used its share.

mod scheduler;
mod statements;

use std::collections::BTreeMap;

use crate::ast::Span;
use crate::interp::engine::{Engine, Frame, Reaction, RunState, TASK_COUNT, Wait};
use crate::interp::value::Value;

pub(crate) use scheduler::Scheduler;

/// The fields of the engine that belong to the task running: swapped in and out on a switch.
#[derive(Debug)]
pub(crate) struct TaskState {
    pub frames: Vec<Frame>,
    pub wait: Option<Wait>,
    pub state: RunState,
    pub pause_requested: bool,
    pub error_trap: Option<String>,
    pub reactions: Vec<Reaction>,
    pub priority: i64,
    pub triggered: bool,
    pub motion_span: Span,
    pub failed_frames: Vec<Frame>,
    pub type_pending: String,
}

impl Default for TaskState {
    fn default() -> Self {
        TaskState {
            frames: Vec::new(),
            wait: None,
            state: RunState::Idle,
            pause_requested: false,
            error_trap: None,
            reactions: Vec::new(),
            priority: 0,
            triggered: false,
            motion_span: Span::at(0),
            failed_frames: Vec::new(),
            type_pending: String::new(),
        }
    }
}

/// What the engine knows of a task besides its running state (never swapped).
#[derive(Debug, Default)]
pub(crate) struct TaskInfo {
    /// The task's event flag (SET.EVENT, CLEAR.EVENT, WAIT.EVENT 1, GET.EVENT).
    pub event: bool,
    /// The program EXECUTE last started in the task (key), for its next cycles.
    pub program: Option<String>,
    /// Its arguments (by value), for its next cycles.
    pub args: Vec<Value>,
    /// Cycles still to run after the current one (negative: for ever).
    pub cycles_left: i64,
    /// IOSTAT of each logical unit the task used (1 success, 0 pending, negative a V+ code).
    pub io_status: BTreeMap<i64, i32>,
    /// Logical units other than the robot the task has attached, with their device (the
    /// devices' input and output are not simulated yet).
    pub attached: BTreeMap<i64, String>,
    /// When the task last ran (the scheduler's counter), for round robin.
    pub last_run: u64,
    /// Instructions run in the current time slice.
    pub used: u32,
    /// The task has waited in this control period: it runs again after the tick.
    pub yielded: bool,
    /// The task used its share of the current time slice.
    pub out_of_slice: bool,
    /// The task waited in the last period: its first step after the tick takes the wait's
    /// check that follows a tick (as one task's wait does right after its own tick).
    pub after_tick: bool,
    /// The source line the task waited at (the trace's line when it owns the robot).
    pub yield_line: u32,
}

/// A task's slot: its parked state (empty while it is the current task) and its information.
#[derive(Debug, Default)]
pub(crate) struct TaskSlot {
    pub parked: TaskState,
    pub info: TaskInfo,
}

/// A fresh slot for every task.
pub(crate) fn new_slots() -> Vec<TaskSlot> {
    (0..TASK_COUNT).map(|_| TaskSlot::default()).collect()
}

/// Swaps the engine's task fields with `state`.
macro_rules! swap_fields {
    ($engine:expr, $state:expr, $($field:ident),*) => {
        $(std::mem::swap(&mut $engine.$field, &mut $state.$field);)*
    };
}

impl Engine {
    /// Makes `task` the current task: the current one's state is parked, `task`'s taken in.
    pub(crate) fn switch_task(&mut self, task: usize) {
        if task == self.current_task {
            return;
        }
        let mut slot = std::mem::take(&mut self.tasks[self.current_task].parked);
        self.swap_task_state(&mut slot);
        self.tasks[self.current_task].parked = slot;
        let mut incoming = std::mem::take(&mut self.tasks[task].parked);
        self.swap_task_state(&mut incoming);
        self.current_task = task;
    }

    fn swap_task_state(&mut self, state: &mut TaskState) {
        swap_fields!(
            self,
            state,
            frames,
            wait,
            state,
            pause_requested,
            error_trap,
            reactions,
            priority,
            triggered,
            motion_span,
            failed_frames,
            type_pending
        );
    }

    /// The run state of `task`, wherever its state is.
    pub(crate) fn task_run_state(&self, task: usize) -> &RunState {
        if task == self.current_task {
            &self.state
        } else {
            &self.tasks[task].parked.state
        }
    }

    /// The call stack of `task`.
    pub(crate) fn task_frames(&self, task: usize) -> &[Frame] {
        if task == self.current_task {
            &self.frames
        } else {
            &self.tasks[task].parked.frames
        }
    }

    /// Whether `task` is running or paused (started and not ended).
    pub(crate) fn task_is_live(&self, task: usize) -> bool {
        matches!(
            self.task_run_state(task),
            RunState::Running | RunState::Paused
        )
    }

    /// Whether the robot is attached to the current task.
    pub(crate) fn owns_robot(&self) -> bool {
        self.robot_owner == Some(self.current_task)
    }

    /// The robot's state is the current task's concern: it owns the robot, or nobody does.
    pub(crate) fn robot_is_ours(&self) -> bool {
        self.robot_owner
            .is_none_or(|owner| owner == self.current_task)
    }
}

/// A task's state as the monitor's STATUS and the pendant show it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskStatus {
    /// The task number.
    pub task: usize,
    /// The program at the bottom of its stack (the one EXECUTE started), if any.
    pub program: Option<String>,
    /// Its state in the words of V+'s `TASK(1, n)`.
    pub state: &'static str,
    /// `TASK(1, n)`: 0 idle, 1 completed, 2 error, 3 aborted or paused, 4 executing.
    pub code: i32,
    /// The 1-based source line it is at, if it has a stack.
    pub line: Option<u32>,
    /// Whether it has the robot attached.
    pub robot: bool,
    /// The other logical units it has attached, with their device.
    pub devices: Vec<(i64, String)>,
}

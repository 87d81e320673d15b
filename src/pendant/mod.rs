//! The teach pendant (`rpl pendant`): the course notes' teach-box programming (section 3.3.1)
//! against the simulated arm.
//!
//! One state machine, several front-ends. [`Pendant`] owns an [`crate::interp::Engine`] (so the
//! controller, the cell and the clock `rpl run` uses) and the pendant's own state: mode, speed
//! override, jog increment, enable, E-STOP and power, the jog in progress, COMP mode's program
//! and the module being taught. It takes [`Event`]s, key [`Action`]s and ticks of time, and
//! front-ends read its state back to draw it. It knows nothing of the terminal: the terminal
//! front-end (`rpl pendant` on a terminal, `crate::cli`) maps keys to actions and draws the
//! state with [`screen`]; the headless front-end ([`script`]) reads actions from a script and
//! applies them with simulated time; events are serde data, so another front-end could send them
//! over a channel.
//!
//! Every motion is planned by the planner and stepped by the controller like a program's, so the
//! trace, the events and the cell see jogs exactly as they see `MOVE` and `MOVES`.

mod action;
mod comp;
mod error;
mod jog;
mod machine;
mod record;
pub mod report;
mod respond;
pub mod screen;
pub mod script;
mod teach;

pub use action::{Action, Axis, Event, Hand, Increment, JogBy, Mode};
pub use error::{PendantError, Refusal};
pub use jog::{CONTACT_PRESS, MANUAL_ROTATION_SPEED, MANUAL_TOOL_SPEED};
pub use machine::{
    CompState, DEFAULT_SPEED, ENABLE_TIMEOUT, JOG_TIMEOUT, Notice, Pendant, PendantOptions,
    PointView, SPEED_NOTCHES,
};

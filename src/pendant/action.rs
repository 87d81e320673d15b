//! What goes into the pendant's state machine: [`Event`]s, which are key [`Action`]s (what a
//! pendant button does, independent of which key or script line produced it) and ticks of time.
//! Every type here is plain data with serde, so that another front-end (a browser page, a test
//! client) can send the same events over a channel.

use serde::{Deserialize, Serialize};

/// The pendant's mode (the V+ MCP's mode keys, and the FREE).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// Jog one joint.
    Joint,
    /// Jog along and about the world X, Y, Z axes at the tool point.
    World,
    /// Jog along and about the tool's own axes.
    Tool,
    /// Type a joint's value; the joint moves there at jog speed.
    Free,
    /// Program control: STEP, RUN, HOLD the program being taught.
    Comp,
}

impl Mode {
    /// Every mode, in the order the mode key cycles through them.
    pub const ALL: [Mode; 5] = [Mode::Joint, Mode::World, Mode::Tool, Mode::Free, Mode::Comp];

    /// The name on the pendant's display (`JOINT`, ...).
    pub fn label(self) -> &'static str {
        match self {
            Mode::Joint => "JOINT",
            Mode::World => "WORLD",
            Mode::Tool => "TOOL",
            Mode::Free => "FREE",
            Mode::Comp => "COMP",
        }
    }

    /// The name in scripts and JSON (`joint`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Mode::Joint => "joint",
            Mode::World => "world",
            Mode::Tool => "tool",
            Mode::Free => "free",
            Mode::Comp => "comp",
        }
    }

    /// Whether the operator moves the arm by hand in this mode (the 250 mm/s cap applies).
    pub fn is_manual(self) -> bool {
        self != Mode::Comp
    }

    /// Whether jog keys move along or about Cartesian axes.
    pub fn is_cartesian(self) -> bool {
        matches!(self, Mode::World | Mode::Tool)
    }

    /// The next mode of the cycle (`forward`) or the one before it.
    pub fn cycled(self, forward: bool) -> Mode {
        let i = Mode::ALL.iter().position(|m| *m == self).unwrap_or(0);
        let n = Mode::ALL.len();
        Mode::ALL[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }]
    }
}

/// What a jog key moves: a joint (from 0) in JOINT and FREE mode, a Cartesian axis in WORLD and
/// TOOL mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// Joint `n`, counted from 0 (joint 1 is `Joint(0)`).
    Joint(usize),
    /// Translation along X.
    X,
    /// Translation along Y.
    Y,
    /// Translation along Z.
    Z,
    /// Rotation about X.
    Rx,
    /// Rotation about Y.
    Ry,
    /// Rotation about Z.
    Rz,
}

impl Axis {
    /// The Cartesian axes in key order (X, Y, Z, RX, RY, RZ).
    pub const CARTESIAN: [Axis; 6] = [Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz];

    /// The axis of jog key `index` (from 0) in `mode`: joint `index`, or the Cartesian axis.
    pub fn for_key(mode: Mode, index: usize) -> Option<Axis> {
        if mode.is_cartesian() {
            Axis::CARTESIAN.get(index).copied()
        } else {
            Some(Axis::Joint(index))
        }
    }

    /// A translation (X, Y, Z) rather than a rotation.
    pub fn is_translation(self) -> bool {
        matches!(self, Axis::X | Axis::Y | Axis::Z)
    }

    /// The unit vector index (0, 1, 2) of a Cartesian axis.
    pub fn component(self) -> Option<usize> {
        match self {
            Axis::X | Axis::Rx => Some(0),
            Axis::Y | Axis::Ry => Some(1),
            Axis::Z | Axis::Rz => Some(2),
            Axis::Joint(_) => None,
        }
    }

    /// As scripts write it: `j2`, `x`, `rz`.
    pub fn name(self) -> String {
        match self {
            Axis::Joint(j) => format!("j{}", j + 1),
            Axis::X => "x".into(),
            Axis::Y => "y".into(),
            Axis::Z => "z".into(),
            Axis::Rx => "rx".into(),
            Axis::Ry => "ry".into(),
            Axis::Rz => "rz".into(),
        }
    }
}

/// The jog increment: continuous while the key repeats, or one step per press.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Increment {
    /// Moves while the key repeats; stops [`crate::pendant::JOG_TIMEOUT`] after the last repeat.
    Continuous,
    /// One step per press, mm or degrees.
    Step(f64),
}

impl Increment {
    /// The cycle of the increment key: continuous, 0.1, 1, 10.
    pub const CYCLE: [Increment; 4] = [
        Increment::Continuous,
        Increment::Step(0.1),
        Increment::Step(1.0),
        Increment::Step(10.0),
    ];

    /// The next increment of the cycle.
    pub fn cycled(self) -> Increment {
        let i = Increment::CYCLE
            .iter()
            .position(|c| *c == self)
            .unwrap_or(0);
        Increment::CYCLE[(i + 1) % Increment::CYCLE.len()]
    }
}

/// How far a jog key moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "by", content = "value", rename_all = "lowercase")]
pub enum JogBy {
    /// As the increment says: one step, or continuously while the key repeats.
    Increment,
    /// Exactly this far, mm or degrees (a step of this size).
    Distance(f64),
    /// Continuously while the key repeats, whatever the increment (a held key in a script).
    Hold,
}

/// The jaws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Hand {
    /// Open fully (OPENI).
    Open,
    /// Close (CLOSEI): on a box between the jaws, it is held.
    Close,
}

/// One pendant action: what a key or a script line asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "action", rename_all = "snake_case")]
pub enum Action {
    /// Select a mode.
    Mode { mode: Mode },
    /// The mode key: the next (or previous) mode.
    CycleMode { forward: bool },
    /// The enable (deadman) key: toggles enable.
    ToggleEnable,
    /// Enable on or off (scripts).
    Enable { on: bool },
    /// A jog key pressed or repeating, in the positive or negative direction of `axis`.
    Jog {
        axis: Axis,
        positive: bool,
        by: JogBy,
    },
    /// A jog key let go (front-ends that can see it): the continuous jog brakes now.
    JogRelease,
    /// FREE mode: move joint `joint` (from 0) to `value` at jog speed.
    Free { joint: usize, value: f64 },
    /// Speed override, percent (1–100).
    Speed { percent: f64 },
    /// The speed keys: one notch up or down.
    SpeedStep { up: bool },
    /// The increment key: the next increment.
    CycleIncrement,
    /// Set the increment.
    Increment { increment: Increment },
    /// Record the current pose as the next location (`p1`, `p2`, …) or under `name`.
    Record { name: Option<String> },
    /// Open or close the jaws.
    Hand { hand: Hand },
    /// Emergency stop: the arm brakes at once, power goes off, a program is aborted.
    EStop,
    /// Reset after an E-STOP: power on again.
    Reset,
    /// COMP mode: execute the next line of the program (and let its motion finish).
    Step,
    /// COMP mode: run the program on (from the start, or from where it was held).
    Run,
    /// COMP mode: hold (pause) the program where it is.
    Hold,
}

impl Action {
    /// Whether the action asks for motion (and so needs enable, power and no E-STOP).
    pub fn moves(&self) -> bool {
        matches!(
            self,
            Action::Jog { .. } | Action::Free { .. } | Action::Step | Action::Run
        )
    }
}

/// One input of the state machine.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum Event {
    /// A key action.
    Key(Action),
    /// `seconds` of time passed (wall-clock time in the terminal, simulated time in scripts).
    Tick { seconds: f64 },
}

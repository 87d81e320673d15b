//! The controller's system state beyond the arm: robot power, calibration, the emergency stop,
//! the V+ system switches (`ENABLE`, `DISABLE`, `SWITCH`) and system parameters
//! (`PARAMETER`), as the V+ Language User's Guide (chapter 7, Tables 7-1 and 7-2) and the
//! Reference Guide's switch and parameter entries describe them.
//!
//! Names are resolved as V+ does: a name may be abbreviated to the shortest prefix that is
//! unique ([`resolve_switch`], [`resolve_parameter`]).

/// What a switch does in RPL.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SwitchUse {
    /// Its effect is simulated (the text says what it does).
    Modelled(&'static str),
    /// It is kept, read back by SWITCH(), and changes nothing in the simulation (the text
    /// says why).
    Flag(&'static str),
}

/// One V+ system switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SwitchInfo {
    /// The name, upper case.
    pub name: &'static str,
    /// Its V+ default (the User's Guide Table 7-2, or the Reference Guide's entry).
    pub default: bool,
    /// Whether it is an array of switches, one per robot (`ROBOT[n]`).
    pub indexed: bool,
    /// What RPL does with it.
    pub effect: SwitchUse,
}

const fn switch(name: &'static str, default: bool, effect: SwitchUse) -> SwitchInfo {
    SwitchInfo {
        name,
        default,
        indexed: false,
        effect,
    }
}

use SwitchUse::{Flag, Modelled};

/// The V+ system switches (the Reference Guide's system switch entries and the User's Guide
/// Table 7-2), in alphabetical order.
pub const SWITCHES: &[SwitchInfo] = &[
    switch(
        "AUTO.POWER.OFF",
        false,
        Flag("RPL has no HIGH POWER button whose use it would change"),
    ),
    switch("BELT", false, Flag("RPL has no conveyor tracking")),
    switch(
        "CP",
        true,
        Modelled(
            "continuous-path motion: consecutive motions blend; disabled, every motion ends at rest",
        ),
    ),
    switch(
        "DECEL.100",
        false,
        Flag("RPL's ACCEL always clamps at 100 percent"),
    ),
    switch(
        "DRY.RUN",
        false,
        Modelled(
            "motions need neither power nor calibration; the monitor puts the arm back where a run started",
        ),
    ),
    switch("FORCE", false, Flag("RPL has no stop-on-force option")),
    switch("INTERACTIVE", true, Flag("RPL asks for no confirmations")),
    switch(
        "MCP.MESSAGE",
        false,
        Flag("error messages always go to the terminal"),
    ),
    switch("MCS.MESSAGE", false, Flag("RPL has no MCS instruction")),
    switch(
        "MESSAGES",
        true,
        Modelled("when disabled, TYPE output is not shown (its events are still recorded)"),
    ),
    switch("MONITORS", false, Flag("RPL has one processor")),
    switch(
        "POWER",
        false,
        Modelled("robot power: off, motions are refused and a motion in progress brakes"),
    ),
    switch("RETRY", false, Flag("RPL has no front panel")),
    SwitchInfo {
        name: "ROBOT",
        default: true,
        indexed: true,
        effect: Flag("the controller has one robot, always accessed"),
    },
    switch(
        "SCALE.ACCEL",
        true,
        Flag("accelerations are not scaled with the program speed"),
    ),
    switch(
        "SCALE.ACCEL.ROT",
        true,
        Flag("accelerations are not scaled with the program speed"),
    ),
    switch("SET.SPEED", true, Flag("the pendant's speed is its own")),
    switch(
        "TRACE",
        false,
        Flag("statements are not listed as they run"),
    ),
    switch(
        "UPPER",
        true,
        Flag("string comparisons stay exact (V+ compares ignoring case while it is enabled)"),
    ),
];

/// One V+ system parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterInfo {
    /// The name, upper case.
    pub name: &'static str,
    /// Its V+ default (User's Guide Table 7-1).
    pub default: f64,
    /// Its range.
    pub min: f64,
    /// Its range.
    pub max: f64,
    /// What RPL does with it.
    pub effect: SwitchUse,
}

/// The V+ basic system parameters (User's Guide Table 7-1), in alphabetical order.
pub const PARAMETERS: &[ParameterInfo] = &[
    ParameterInfo {
        name: "BELT.MODE",
        default: 0.0,
        min: 0.0,
        max: 14.0,
        effect: Flag("RPL has no conveyor tracking"),
    },
    ParameterInfo {
        name: "HAND.TIME",
        default: 0.05,
        min: 0.0,
        max: 1e18,
        effect: Modelled(
            "OPENI, CLOSEI and RELAXI wait at least this long (seconds) after the jaws start",
        ),
    },
    ParameterInfo {
        name: "KERMIT.RETRY",
        default: 15.0,
        min: 1.0,
        max: 1000.0,
        effect: Flag("RPL has no Kermit protocol"),
    },
    ParameterInfo {
        name: "KERMIT.TIMEOUT",
        default: 8.0,
        min: 1.0,
        max: 95.0,
        effect: Flag("RPL has no Kermit protocol"),
    },
    ParameterInfo {
        name: "NOT.CALIBRATED",
        default: 7.0,
        min: 0.0,
        max: 7.0,
        effect: Modelled("bit 1 set: robot 1 is not calibrated (CALIBRATE clears it)"),
    },
    ParameterInfo {
        name: "SCREEN.TIMEOUT",
        default: 0.0,
        min: 0.0,
        max: 16383.0,
        effect: Flag("RPL has no graphics monitor"),
    },
    ParameterInfo {
        name: "TERMINAL",
        default: 4.0,
        min: 0.0,
        max: 4.0,
        effect: Flag("the terminal is the host's"),
    },
];

/// How a name matched a table: the entry, or why not.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Lookup<T> {
    /// The one entry the name (or its prefix) names.
    Found(T),
    /// No entry starts with it.
    Unknown,
    /// Several entries start with it.
    Ambiguous(Vec<&'static str>),
}

fn resolve<T: Copy>(name: &str, entries: &[T], name_of: impl Fn(&T) -> &'static str) -> Lookup<T> {
    let upper = name.to_ascii_uppercase();
    // The User's Guide spells MCP.MESSAGES and MCS.MESSAGES, the Reference Guide without
    // the final S: both name the switch.
    let exact = entries
        .iter()
        .find(|entry| name_of(entry) == upper || format!("{}S", name_of(entry)) == upper);
    if let Some(exact) = exact {
        return Lookup::Found(*exact);
    }
    let matches: Vec<&T> = entries
        .iter()
        .filter(|entry| !upper.is_empty() && name_of(entry).starts_with(upper.as_str()))
        .collect();
    match matches.as_slice() {
        [] => Lookup::Unknown,
        [one] => Lookup::Found(**one),
        many => Lookup::Ambiguous(many.iter().map(|entry| name_of(entry)).collect()),
    }
}

/// The switch a name or unique prefix names (`PO` = POWER, `DRY` = DRY.RUN).
pub fn resolve_switch(name: &str) -> Lookup<SwitchInfo> {
    resolve(name, SWITCHES, |info| info.name)
}

/// The parameter a name or unique prefix names (`H` = HAND.TIME).
pub fn resolve_parameter(name: &str) -> Lookup<ParameterInfo> {
    resolve(name, PARAMETERS, |info| info.name)
}

/// Why robot power went off while the robot moved: the robot's task fails at its motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PowerFault {
    /// The emergency stop, at this simulated time.
    EStop(f64),
    /// Power was turned off.
    PowerOff,
}

/// The state: switches, parameters, power, calibration, the emergency stop.
#[derive(Debug, Clone, PartialEq)]
pub struct SystemState {
    switches: Vec<Vec<bool>>,
    parameters: Vec<f64>,
    /// The emergency stop is pressed.
    pub estop: bool,
}

impl Default for SystemState {
    /// V+'s defaults, except that power is on and the robot calibrated: RPL's arm is ready
    /// to move, as programs written for a running cell expect (a cell file can start cold);
    /// and HAND.TIME is 0 (V+: 0.05 s), because RPL's jaws take their own travel time, which
    /// V+'s HAND.TIME stands in for on a pneumatic hand it cannot sense (a program sets it to
    /// wait longer).
    fn default() -> Self {
        let mut state = SystemState {
            switches: SWITCHES.iter().map(|info| vec![info.default]).collect(),
            parameters: PARAMETERS.iter().map(|info| info.default).collect(),
            estop: false,
        };
        state.set_switch("POWER", None, true);
        state.set_parameter("NOT.CALIBRATED", 0.0);
        state.set_parameter("HAND.TIME", 0.0);
        state
    }
}

impl SystemState {
    fn switch_index(name: &str) -> usize {
        SWITCHES
            .iter()
            .position(|info| info.name == name)
            .expect("a switch of the table")
    }

    fn parameter_index(name: &str) -> usize {
        PARAMETERS
            .iter()
            .position(|info| info.name == name)
            .expect("a parameter of the table")
    }

    /// Switch `name` (a table name), element `index` of an indexed switch (1-based; `None`
    /// or 0: all of them when setting, the first when reading).
    pub fn switch(&self, name: &str, index: Option<usize>) -> bool {
        let values = &self.switches[Self::switch_index(name)];
        let at = index.unwrap_or(1).max(1) - 1;
        values.get(at).copied().unwrap_or(values[0])
    }

    /// Sets switch `name` (see [`SystemState::switch`] for `index`).
    pub fn set_switch(&mut self, name: &str, index: Option<usize>, on: bool) {
        let values = &mut self.switches[Self::switch_index(name)];
        match index {
            Some(at) if at >= 1 => {
                if values.len() < at {
                    let fill = values[0];
                    values.resize(at, fill);
                }
                values[at - 1] = on;
            }
            _ => values.iter_mut().for_each(|value| *value = on),
        }
    }

    /// Parameter `name` (a table name).
    pub fn parameter(&self, name: &str) -> f64 {
        self.parameters[Self::parameter_index(name)]
    }

    /// Sets parameter `name`, clamped to its range.
    pub fn set_parameter(&mut self, name: &str, value: f64) {
        let index = Self::parameter_index(name);
        let info = &PARAMETERS[index];
        self.parameters[index] = value.clamp(info.min, info.max);
    }

    /// Robot power.
    pub fn power(&self) -> bool {
        self.switch("POWER", None)
    }

    /// Whether robot 1 is calibrated (NOT.CALIBRATED bit 1 clear).
    pub fn calibrated(&self) -> bool {
        (self.parameter("NOT.CALIBRATED") as i64) & 1 == 0
    }

    /// Calibrates robot 1 (clears NOT.CALIBRATED).
    pub fn set_calibrated(&mut self, calibrated: bool) {
        let bits = self.parameter("NOT.CALIBRATED") as i64;
        let bits = if calibrated { bits & !1 } else { bits | 1 };
        self.set_parameter("NOT.CALIBRATED", bits as f64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_abbreviate_to_a_unique_prefix() {
        assert!(matches!(resolve_switch("po"), Lookup::Found(info) if info.name == "POWER"));
        assert!(matches!(resolve_switch("DRY"), Lookup::Found(info) if info.name == "DRY.RUN"));
        assert!(matches!(resolve_switch("cp"), Lookup::Found(info) if info.name == "CP"));
        // The User's Guide's example: ME is MESSAGES... but MCP.MESSAGE and MCS.MESSAGE start
        // with M too; ME alone is MESSAGES.
        assert!(matches!(resolve_switch("ME"), Lookup::Found(info) if info.name == "MESSAGES"));
        assert!(
            matches!(resolve_switch("SCALE.ACCEL"), Lookup::Found(info) if info.name == "SCALE.ACCEL")
        );
        assert!(matches!(resolve_switch("M"), Lookup::Ambiguous(_)));
        assert_eq!(resolve_switch("NOSUCH"), Lookup::Unknown);
        // UG: "HAND.TIME can be abbreviated to H".
        assert!(matches!(resolve_parameter("H"), Lookup::Found(info) if info.name == "HAND.TIME"));
    }

    #[test]
    fn defaults_are_v_plus_but_the_arm_is_ready() {
        let state = SystemState::default();
        assert!(state.power() && state.calibrated());
        assert!(state.switch("CP", None) && state.switch("UPPER", None));
        assert!(!state.switch("DRY.RUN", None));
        assert_eq!(state.parameter("HAND.TIME"), 0.0);
        assert_eq!(state.parameter("NOT.CALIBRATED"), 0.0);
        let mut state = state;
        state.set_parameter("TERMINAL", 9.0);
        assert_eq!(state.parameter("TERMINAL"), 4.0);
        state.set_switch("ROBOT", Some(2), false);
        assert!(state.switch("ROBOT", Some(1)) && !state.switch("ROBOT", Some(2)));
        state.set_calibrated(false);
        assert_eq!(state.parameter("NOT.CALIBRATED"), 1.0);
    }
}

//! Machine-state functions through a fake [`MachineState`].

use std::collections::{BTreeMap, BTreeSet};

use rpl::geometry::{Pose, trans};
use rpl::interp::functions::{MachineState, SpeedSetting, call_machine, defined};
use rpl::interp::{Value, ValueError};

struct Fake {
    on: BTreeSet<i64>,
    timers: BTreeMap<i64, f64>,
    variables: BTreeSet<String>,
}

impl MachineState for Fake {
    fn here(&self) -> Result<Pose, ValueError> {
        Ok(trans(480.0, 0.0, 500.0, 0.0, 180.0, -90.0))
    }
    fn signal(&self, number: i64) -> Result<bool, ValueError> {
        Ok(self.on.contains(&number))
    }
    fn timer(&self, number: i64) -> Result<f64, ValueError> {
        self.timers
            .get(&number)
            .copied()
            .ok_or_else(|| ValueError::MachineState {
                function: "TIMER".into(),
                message: format!("no timer {number}"),
                help: "timers are 1 to 15".into(),
            })
    }
    fn speed(&self, setting: SpeedSetting) -> f64 {
        match setting {
            SpeedSetting::Monitor => 50.0,
            SpeedSetting::Program => 30.0,
        }
    }
    fn hand_opening(&self) -> f64 {
        42.5
    }
    fn held(&self) -> bool {
        true
    }
    fn force(&self) -> f64 {
        -3.5
    }
    fn proximity(&self) -> f64 {
        12.25
    }
    fn triggered(&self) -> bool {
        false
    }
    fn is_defined(&self, name: &str, _index: Option<&[f64]>) -> Result<bool, ValueError> {
        Ok(self.variables.contains(&name.to_ascii_lowercase()))
    }
}

fn fake() -> Fake {
    Fake {
        on: [1, 1001, 2005].into_iter().collect(),
        timers: [(3, 1.25)].into_iter().collect(),
        variables: ["pick".to_string()].into_iter().collect(),
    }
}

fn real(name: &str, args: &[f64]) -> f64 {
    let args: Vec<Value> = args.iter().map(|x| Value::Real(*x)).collect();
    match call_machine(name, &args, &fake()) {
        Ok(Value::Real(x)) => x,
        other => panic!("{name}{args:?} gave {other:?}"),
    }
}

#[test]
fn sig_tests_on_and_off() {
    assert_eq!(real("SIG", &[1001.0]), -1.0);
    assert_eq!(real("SIG", &[1002.0]), 0.0);
    // SIG(-n) is true while n is off.
    assert_eq!(real("SIG", &[-1002.0]), -1.0);
    assert_eq!(real("SIG", &[-1001.0]), 0.0);
    // Several signals: true only when all are as asked.
    assert_eq!(real("sig", &[1.0, 1001.0, -1003.0, 2005.0]), -1.0);
    assert_eq!(real("SIG", &[1.0, 1003.0]), 0.0);
}

#[test]
fn sig_rejects_numbers_outside_the_ranges() {
    for (args, bad) in [
        (vec![0.0], 0),
        (vec![1.0, 1000.0], 1),
        (vec![3000.0], 0),
        (vec![1.5], 0),
    ] {
        let values: Vec<Value> = args.iter().map(|x| Value::Real(*x)).collect();
        let e = call_machine("SIG", &values, &fake()).unwrap_err();
        assert_eq!(e.code_str(), "rpl::runtime::bad_argument", "{args:?}");
        assert_eq!(e.argument(), Some(bad));
    }
}

#[test]
fn other_machine_functions() {
    assert_eq!(real("TIMER", &[3.0]), 1.25);
    assert_eq!(real("SPEED", &[1.0]), 50.0);
    assert_eq!(real("SPEED", &[2.0]), 30.0);
    assert_eq!(real("HAND", &[]), 42.5);
    assert_eq!(real("HELD", &[]), -1.0);
    assert_eq!(real("FORCE", &[]), -3.5);
    assert_eq!(real("PROXIMITY", &[]), 12.25);
    assert_eq!(real("TRIGGERED", &[]), 0.0);
    let Ok(Value::Trans(p)) = call_machine("here", &[], &fake()) else {
        panic!("HERE did not give a transformation");
    };
    assert_eq!(p.translation.vector.x, 480.0);
}

#[test]
fn machine_errors() {
    let state = fake();
    let e = call_machine("TIMER", &[Value::Real(9.0)], &state).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::machine_state");
    let e = call_machine("SPEED", &[Value::Real(3.0)], &state).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::bad_argument");
    let e = call_machine("HAND", &[Value::Real(1.0)], &state).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::arity");
    let e = call_machine("SIG", &[], &state).unwrap_err();
    assert_eq!(e.to_string(), "SIG takes at least 1 argument, got 0");
    let e = call_machine("SIN", &[Value::Real(1.0)], &state).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::unknown_function");
    let e = call_machine("TIMER", &[Value::Str("1".into())], &state).unwrap_err();
    assert_eq!(e.code_str(), "rpl::runtime::type_mismatch");
}

#[test]
fn defined_asks_the_state() {
    assert_eq!(defined(&fake(), "PICK", None), Ok(Value::Real(-1.0)));
    assert_eq!(defined(&fake(), "place", None), Ok(Value::Real(0.0)));
}

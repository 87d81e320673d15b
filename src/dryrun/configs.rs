//! `rpl check --configs all`: for a program that sets no configuration (no LEFTY, RIGHTY,
//! ABOVE, BELOW, FLIP, NOFLIP), the dry run is repeated once per configuration set of the robot,
//! each asking every joint-interpolated motion to a pose for that set, and each set is reported
//! clean or not.
//!
//! The sets are those the robot's closed-form solver labels (`kinematics::configuration`):
//! eight for a PUMA-type arm (shoulder × elbow × wrist), four for the 5-DoF anthropomorphic
//! arm (shoulder × elbow), two for a SCARA or planar arm (shoulder); an arm solved numerically
//! has none.

use crate::ast::{Item, Module, StmtKind};
use crate::cell::Cell;
use crate::dryrun::{Options, Problem, Severity, run};
use crate::interp::compile::{LineIndex, Op, compile};
use crate::kinematics::{ConfigRequest, Elbow, Shoulder, Wrist, configuration};
use crate::robot::Robot;

/// A configuration request from words: `lefty,below,flip` (any case, any subset).
pub fn parse_request(text: &str) -> Result<ConfigRequest, String> {
    let mut request = ConfigRequest::default();
    for word in text.split(',').map(str::trim).filter(|w| !w.is_empty()) {
        match word.to_ascii_lowercase().as_str() {
            "lefty" => request.shoulder = Some(Shoulder::Lefty),
            "righty" => request.shoulder = Some(Shoulder::Righty),
            "above" => request.elbow = Some(Elbow::Above),
            "below" => request.elbow = Some(Elbow::Below),
            "flip" => request.wrist = Some(Wrist::Flip),
            "noflip" => request.wrist = Some(Wrist::NoFlip),
            other => {
                return Err(format!(
                    "`{other}` is no configuration (lefty, righty, above, below, flip, noflip)"
                ));
            }
        }
    }
    Ok(request)
}

/// Every configuration set of `robot`, in a fixed order (righty before lefty, above before
/// below, noflip before flip); empty for an arm without labelled configurations.
pub fn configuration_sets(robot: &Robot) -> Vec<ConfigRequest> {
    let Some(labels) = configuration(robot, &robot.ready) else {
        return Vec::new();
    };
    let shoulders: Vec<Option<Shoulder>> = match labels.shoulder {
        Some(_) => vec![Some(Shoulder::Righty), Some(Shoulder::Lefty)],
        None => vec![None],
    };
    let elbows: Vec<Option<Elbow>> = match labels.elbow {
        Some(_) => vec![Some(Elbow::Above), Some(Elbow::Below)],
        None => vec![None],
    };
    let wrists: Vec<Option<Wrist>> = match labels.wrist {
        Some(_) => vec![Some(Wrist::NoFlip), Some(Wrist::Flip)],
        None => vec![None],
    };
    let mut sets = Vec::new();
    for &shoulder in &shoulders {
        for &elbow in &elbows {
            for &wrist in &wrists {
                let request = ConfigRequest {
                    shoulder,
                    elbow,
                    wrist,
                };
                if !request.is_empty() {
                    sets.push(request);
                }
            }
        }
    }
    sets
}

/// Whether any program of `module` has a configuration statement.
pub fn sets_configuration(module: &Module, source: &str) -> bool {
    let lines = LineIndex::new(source);
    module.items.iter().any(|item| match item {
        Item::Program(program) => compile(program, &lines).code.iter().any(
            |instr| matches!(&instr.op, Op::Stmt(stmt) if matches!(stmt.kind, StmtKind::Config(_))),
        ),
        _ => false,
    })
}

/// The dry run in one configuration set.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigOutcome {
    /// The set tried.
    pub config: ConfigRequest,
    /// Its errors.
    pub errors: usize,
    /// Its warnings.
    pub warnings: usize,
    /// The first error, if any.
    pub first_error: Option<Problem>,
}

impl ConfigOutcome {
    /// Whether the program runs without an error in this set.
    pub fn is_clean(&self) -> bool {
        self.errors == 0
    }
}

/// Why `--configs all` did not try anything.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NotTried {
    /// The program chooses its configurations itself.
    ProgramSetsConfiguration,
    /// The robot has no labelled configurations.
    RobotHasNone,
}

/// Runs the dry run of `options.program` once per configuration set of `robot`.
pub fn try_all(
    module: &Module,
    source: &str,
    file_name: &str,
    robot: &Robot,
    cell: &Cell,
    options: &Options,
) -> Result<Vec<ConfigOutcome>, NotTried> {
    if sets_configuration(module, source) {
        return Err(NotTried::ProgramSetsConfiguration);
    }
    let sets = configuration_sets(robot);
    if sets.is_empty() {
        return Err(NotTried::RobotHasNone);
    }
    Ok(sets
        .into_iter()
        .map(|config| {
            let options = Options {
                config: Some(config),
                ..options.clone()
            };
            let report = run(module, source, file_name, robot, cell, &options);
            ConfigOutcome {
                config,
                errors: report.errors(),
                warnings: report.warnings(),
                first_error: report
                    .problems
                    .into_iter()
                    .find(|p| p.severity == Severity::Error),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::builtin_robot;

    #[test]
    fn each_arm_has_the_sets_its_solver_labels() {
        let count = |name: &str| configuration_sets(&builtin_robot(name).unwrap()).len();
        assert_eq!(count("puma560"), 8);
        assert_eq!(count("anthro5"), 4);
        assert_eq!(count("scara"), 2);
        assert_eq!(count("planar3"), 2);
        assert_eq!(count("ur5"), 0);
    }

    #[test]
    fn words_make_a_request() {
        let r = parse_request("LEFTY, below").unwrap();
        assert_eq!(r.shoulder, Some(Shoulder::Lefty));
        assert_eq!(r.elbow, Some(Elbow::Below));
        assert_eq!(r.wrist, None);
        assert!(parse_request("sideways").is_err());
    }
}

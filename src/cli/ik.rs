//! `rpl ik --robot R --pose "x,y,z,yaw,pitch,roll" [--near "j1,..."] [--all] [--config ...]
//! [--json]`: inverse kinematics (spec section 6).
//!
//! The pose is a V+ transformation (ZYZ′ angles, `TRANS`), of the tool point in the world.
//! Without `--all` it prints the solution closest to `--near` (default: the robot's READY
//! joints) within the joint limits; with `--all`, every solution (closed form) or the distinct
//! ones found from several restarts (numerical). Exit status: 0 solved, 1 no solution (the
//! reason is printed as a diagnostic), 2 bad usage or robot file.

use serde_json::{Value, json};

use super::output::{clean, fixed, parse_numbers};
use super::{Status, eprint_diagnostic};
use crate::geometry::trans;
use crate::kinematics::{
    ConfigRequest, Elbow, IkError, IkSolution, Shoulder, Wrist, solve_all, solve_near,
};
use crate::robot::{DEFAULT_ROBOT, load_robot};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    robot: String,
    /// Tool pose as a V+ transformation: x,y,z (mm), yaw,pitch,roll (deg, Z then new Y then new Z)
    #[arg(long, allow_hyphen_values = true)]
    pose: String,
    /// Joints to stay close to (deg or mm, one per joint); default: the robot's READY pose
    #[arg(long, allow_hyphen_values = true)]
    near: Option<String>,
    /// Print every solution instead of the nearest one
    #[arg(long)]
    all: bool,
    /// Requested configuration, comma-separated: lefty|righty, above|below, flip|noflip
    #[arg(long)]
    config: Option<String>,
    /// Print JSON: {"solutions": [{"joints": [...], "config": ["righty","above","noflip"]}]}
    #[arg(long)]
    json: bool,
}

/// Parses `--config` flags (case-insensitive V+ keywords). Two words for one choice that
/// disagree (`lefty,righty`) contradict each other and are refused; the same word twice is
/// fine.
fn parse_config(text: &str) -> Result<ConfigRequest, String> {
    fn set<T: Copy + PartialEq>(
        slot: &mut Option<(T, String)>,
        value: T,
        word: &str,
    ) -> Result<(), String> {
        match slot {
            Some((old, old_word)) if *old != value => Err(format!(
                "`{old_word}` and `{word}` contradict each other: ask for one of them"
            )),
            _ => {
                *slot = Some((value, word.to_string()));
                Ok(())
            }
        }
    }
    let (mut shoulder, mut elbow, mut wrist) = (None, None, None);
    for item in text.split(',') {
        let word = item.trim().to_ascii_lowercase();
        match word.as_str() {
            "lefty" => set(&mut shoulder, Shoulder::Lefty, &word)?,
            "righty" => set(&mut shoulder, Shoulder::Righty, &word)?,
            "above" => set(&mut elbow, Elbow::Above, &word)?,
            "below" => set(&mut elbow, Elbow::Below, &word)?,
            "flip" => set(&mut wrist, Wrist::Flip, &word)?,
            "noflip" => set(&mut wrist, Wrist::NoFlip, &word)?,
            other => {
                return Err(format!(
                    "`{other}` is not one of lefty, righty, above, below, flip, noflip"
                ));
            }
        }
    }
    Ok(ConfigRequest {
        shoulder: shoulder.map(|(value, _)| value),
        elbow: elbow.map(|(value, _)| value),
        wrist: wrist.map(|(value, _)| value),
    })
}

/// The spec's JSON of an IK answer; `config` only for arms that have one.
pub fn solutions_json(solutions: &[IkSolution]) -> Value {
    let items: Vec<Value> = solutions
        .iter()
        .map(|s| {
            let joints: Vec<f64> = s.joints.iter().copied().map(clean).collect();
            match &s.config {
                Some(c) => json!({ "joints": joints, "config": c.labels() }),
                None => json!({ "joints": joints }),
            }
        })
        .collect();
    json!({ "solutions": items })
}

/// One line per solution: joint values with 3 decimals, then the configuration.
pub fn solutions_text(solutions: &[IkSolution]) -> String {
    let mut out = String::new();
    for s in solutions {
        let joints: Vec<String> = s.joints.iter().map(|v| fixed(*v, 3)).collect();
        out.push_str("joints ");
        out.push_str(&joints.join(" "));
        if let Some(c) = &s.config {
            out.push_str("  config ");
            out.push_str(&c.to_string());
        }
        out.push('\n');
    }
    out
}

pub fn run(args: Args) -> Status {
    let robot = match load_robot(&args.robot) {
        Ok(robot) => robot,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    let pose = match parse_numbers(&args.pose) {
        Ok(v) if v.len() == 6 => trans(v[0], v[1], v[2], v[3], v[4], v[5]),
        Ok(v) => {
            eprintln!(
                "rpl ik: --pose: expected 6 values x,y,z,yaw,pitch,roll, got {}",
                v.len()
            );
            return Status::BadInput;
        }
        Err(message) => {
            eprintln!("rpl ik: --pose: {message}");
            return Status::BadInput;
        }
    };
    let seed = match &args.near {
        None => robot.ready.clone(),
        Some(text) => match parse_numbers(text) {
            Ok(q) if q.len() == robot.dof() => q,
            Ok(q) => {
                eprintln!(
                    "rpl ik: --near: {} has {} joints, got {} value{}",
                    robot.name,
                    robot.dof(),
                    q.len(),
                    if q.len() == 1 { "" } else { "s" }
                );
                return Status::BadInput;
            }
            Err(message) => {
                eprintln!("rpl ik: --near: {message}");
                return Status::BadInput;
            }
        },
    };
    let request = match args.config.as_deref().map(parse_config).transpose() {
        Ok(r) => r.unwrap_or_default(),
        Err(message) => {
            eprintln!("rpl ik: --config: {message}");
            return Status::BadInput;
        }
    };
    let result = if args.all {
        solve_all(&robot, &pose).and_then(|all| {
            let matching: Vec<IkSolution> = all
                .iter()
                .filter(|s| request.accepts(s.config.as_ref()))
                .cloned()
                .collect();
            if matching.is_empty() {
                let mut available: Vec<String> = all
                    .iter()
                    .filter_map(|s| s.config.map(|c| c.to_string()))
                    .collect();
                available.sort();
                available.dedup();
                Err(IkError::NoSolutionForConfig {
                    requested: request.to_string(),
                    available: available.join("; "),
                })
            } else {
                Ok(matching)
            }
        })
    } else {
        solve_near(&robot, &pose, &seed, &request).map(|s| vec![s])
    };
    match result {
        Ok(solutions) => {
            if args.json {
                println!("{}", solutions_json(&solutions));
            } else {
                print!("{}", solutions_text(&solutions));
            }
            Status::Success
        }
        Err(err) => {
            eprint_diagnostic(&err);
            Status::Failed
        }
    }
}

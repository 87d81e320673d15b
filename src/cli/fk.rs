//! `rpl fk --robot R --joints "j1,...,jn" [--json]`: the tool pose for given joint values
//! (spec section 6). Joint values are degrees (revolute) or millimetres (prismatic).

use super::output::{parse_numbers, pose_json, pose_text};
use crate::numtext::Num;

use super::{Status, eprint_diagnostic};
use crate::kinematics::forward;
use crate::robot::{DEFAULT_ROBOT, load_robot};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot's name (see `rpl robots`) or a robot file
    #[arg(long, default_value = DEFAULT_ROBOT)]
    robot: String,
    /// Joint values, comma-separated: degrees for revolute joints, mm for prismatic ones
    #[arg(long, allow_hyphen_values = true)]
    joints: String,
    /// Print JSON: {"matrix": [[...4 rows]], "trans": [x,y,z,yaw,pitch,roll], "rpy": [x,y,z,rx,ry,rz]}
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Status {
    let robot = match load_robot(&args.robot) {
        Ok(robot) => robot,
        Err(err) => {
            eprint_diagnostic(&err);
            return Status::BadInput;
        }
    };
    let q = match parse_numbers(&args.joints) {
        Ok(q) => q,
        Err(message) => {
            eprintln!("rpl fk: --joints: {message}");
            return Status::BadInput;
        }
    };
    if q.len() != robot.dof() {
        eprintln!(
            "rpl fk: --joints: {} has {} joints, got {} value{}",
            robot.name,
            robot.dof(),
            q.len(),
            if q.len() == 1 { "" } else { "s" }
        );
        return Status::BadInput;
    }
    // Forward kinematics is defined outside the limits too; say so, but answer.
    for (i, (value, joint)) in q.iter().zip(&robot.joints).enumerate() {
        if !joint.within_limits(*value) {
            eprintln!(
                "rpl fk: warning: joint {} value {} is outside its limits [{}, {}]",
                i + 1,
                Num(*value),
                Num(joint.limits[0]),
                Num(joint.limits[1])
            );
        }
    }
    let pose = forward(&robot, &q);
    let finite = pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite());
    if !finite {
        // Joint values far outside the limits can add up past 1.8e308 (two prismatic joints
        // along one axis); no infinity is printed as an answer.
        eprintln!(
            "rpl fk: the tool pose is not a finite number: the joint values are too large (keep them near the joint limits)"
        );
        return Status::BadInput;
    }
    if args.json {
        println!("{}", pose_json(&pose));
    } else {
        print!("{}", pose_text(&pose));
    }
    Status::Success
}

//! `rpl robots [NAME]`: lists the built-in robots, or prints one robot's DH table, limits,
//! speeds, base and tool frames and READY pose. NAME may also be a robot file.

use super::output::fixed;
use super::{Status, eprint_diagnostic};
use crate::geometry::to_rpy;
use crate::robot::{
    DEFAULT_ROBOT, DhConvention, JointKind, Robot, builtin_names, builtin_robot, load_robot,
};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in robot's name or a robot file: print its DH table and limits
    name: Option<String>,
}

pub fn run(args: Args) -> Status {
    match args.name {
        None => {
            print!("{}", list_text());
            Status::Success
        }
        Some(name) => match load_robot(&name) {
            Ok(robot) => {
                print!("{}", robot_text(&robot));
                Status::Success
            }
            Err(err) => {
                eprint_diagnostic(&err);
                Status::BadInput
            }
        },
    }
}

/// One line per built-in robot: name, DoF, description.
fn list_text() -> String {
    let mut out = String::new();
    for name in builtin_names() {
        let Some(robot) = builtin_robot(name) else {
            out.push_str(&format!("{name:<12} (does not load)\n"));
            continue;
        };
        let default = if *name == DEFAULT_ROBOT {
            " (default)"
        } else {
            ""
        };
        out.push_str(&format!(
            "{name:<12} {} DoF  {}{default}\n",
            robot.dof(),
            robot.description
        ));
    }
    out
}

fn frame_text(label: &str, pose: &crate::geometry::Pose) -> String {
    let c = to_rpy(pose);
    format!(
        "{label}  xyz [{}, {}, {}] mm  rpy [{}, {}, {}] deg\n",
        fixed(c[0], 3),
        fixed(c[1], 3),
        fixed(c[2], 3),
        fixed(c[3], 3),
        fixed(c[4], 3),
        fixed(c[5], 3)
    )
}

/// The full description of one robot.
fn robot_text(robot: &Robot) -> String {
    let mut out = String::new();
    out.push_str(&robot.name);
    if !robot.description.is_empty() {
        out.push_str(&format!(": {}", robot.description));
    }
    out.push('\n');
    let (convention, columns) = match robot.dh {
        DhConvention::Standard => (
            "standard (distal): A_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)",
            ["a_i", "alpha_i", "d_i", "theta_i"],
        ),
        DhConvention::Modified => (
            "modified (proximal, Craig's): A_i = Rx(alpha_i-1) Tx(a_i-1) Rz(theta_i) Tz(d_i)",
            ["a_i-1", "alpha_i-1", "d_i", "theta_i"],
        ),
    };
    out.push_str(&format!("DH convention: {convention}\n"));
    out.push_str(&format!(
        "{:<3} {:<9} {:>10} {:>10} {:>10} {:>10}  {:<22} {:>10} {:>11}\n",
        "j",
        "type",
        format!("{} mm", columns[0]),
        format!("{} deg", columns[1]),
        format!("{} mm", columns[2]),
        format!("{} deg", columns[3]),
        "limits",
        "max vel",
        "max accel"
    ));
    for (i, joint) in robot.joints.iter().enumerate() {
        let n = i + 1;
        // The variable parameter shows as `q<n>+offset`.
        let (d, theta, unit) = match joint.kind {
            JointKind::Revolute => (fixed(joint.d, 3), format!("q{n}{:+}", joint.theta), "deg"),
            JointKind::Prismatic => (format!("q{n}{:+}", joint.d), fixed(joint.theta, 3), "mm"),
        };
        let kind = match joint.kind {
            JointKind::Revolute => "revolute",
            JointKind::Prismatic => "prismatic",
        };
        out.push_str(&format!(
            "{:<3} {:<9} {:>10} {:>10} {:>10} {:>10}  {:<22} {:>10} {:>11}\n",
            n,
            kind,
            fixed(joint.a, 3),
            fixed(joint.alpha, 3),
            d,
            theta,
            format!(
                "[{}, {}] {unit}",
                crate::numtext::Num(joint.limits[0]),
                crate::numtext::Num(joint.limits[1])
            ),
            format!("{} {unit}/s", crate::numtext::Num(joint.max_velocity)),
            format!("{} {unit}/s2", crate::numtext::Num(joint.max_acceleration)),
        ));
    }
    out.push_str(&frame_text("base ", &robot.base));
    out.push_str(&frame_text("tool ", &robot.tool));
    let ready: Vec<String> = robot.ready.iter().map(|q| q.to_string()).collect();
    // A file without `ready` gets the default; one that gives the same pose reads the same.
    let default = if robot.ready == crate::robot::default_ready(&robot.joints) {
        " (the default: each joint's zero clamped into its limits)"
    } else {
        ""
    };
    out.push_str(&format!("ready  [{}]{default}\n", ready.join(", ")));
    out.push_str(&format!(
        "max tool speed  {} mm/s (SPEED 100 for straight-line motions)\n",
        crate::numtext::Num(robot.max_tool_speed)
    ));
    out
}

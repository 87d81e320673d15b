//! `rpl check --perturb tool=2mm,1deg base=5mm,0.5deg --samples N`: is the program robust to
//! calibration errors? The dry run is repeated N times with the robot's tool frame (the flange
//! to the tool point) and base frame (the robot in the world) off by the given bounds, and each
//! motion statement is reported: in how many of the runs it ran clean, and its worst joint-limit
//! margin and manipulability over all of them.
//!
//! The program's locations stay where they were taught, in the world; only the robot is off,
//! as a real cell whose calibration differs from the model: inverse kinematics of the same
//! location then gives other joints, which may pass a limit, come near a singularity or put a
//! link into the cell.
//!
//! Samples are deterministic (a fixed-seed `rng::SplitMix64`) and lie on the bounds, where a
//! calibration error does the most harm: sample k moves each frame by exactly the given
//! distance in a random direction and turns it by exactly the given angle about a random axis
//! (`tool_delta` applied in the tool frame, `base_delta` in the world).

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};
use rayon::prelude::*;

use crate::ast::{Module, Span};
use crate::cell::Cell;
use crate::dryrun::{JointMargin, Options, Problem, Severity, run};
use crate::geometry::Pose;
use crate::rng::SplitMix64;
use crate::robot::Robot;

/// How far one frame may be off: a distance and an angle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Bound {
    /// mm.
    pub mm: f64,
    /// deg.
    pub deg: f64,
}

/// The bounds of `--perturb`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Perturbation {
    /// The tool frame's.
    pub tool: Bound,
    /// The base frame's.
    pub base: Bound,
}

/// The seed of the samples' generator.
pub const SEED: u64 = 0x5eed_2017;

/// Parses `tool=2mm,1deg base=5mm,0.5deg` (items given separately or in one string; either
/// frame, either part, in any order; units required).
pub fn parse_spec(items: &[String]) -> Result<Perturbation, String> {
    let mut perturbation = Perturbation::default();
    let words: Vec<&str> = items.iter().flat_map(|s| s.split_whitespace()).collect();
    if words.is_empty() {
        return Err("give at least one frame: tool=2mm,1deg base=5mm,0.5deg".into());
    }
    for word in words {
        let Some((frame, values)) = word.split_once('=') else {
            return Err(format!(
                "`{word}`: expected FRAME=DISTANCEmm,ANGLEdeg (tool=2mm,1deg)"
            ));
        };
        let bound = match frame.to_ascii_lowercase().as_str() {
            "tool" => &mut perturbation.tool,
            "base" => &mut perturbation.base,
            other => return Err(format!("`{other}`: the frames are tool and base")),
        };
        for value in values.split(',').map(str::trim).filter(|v| !v.is_empty()) {
            let (number, unit) = if let Some(n) = value.strip_suffix("mm") {
                (n, "mm")
            } else if let Some(n) = value.strip_suffix("deg") {
                (n, "deg")
            } else {
                return Err(format!("`{value}`: give a unit, mm or deg (2mm, 0.5deg)"));
            };
            let number: f64 = number
                .trim()
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite() && *v >= 0.0 && *v <= 1000.0)
                .ok_or_else(|| format!("`{value}`: a distance or angle from 0 to 1000 ({unit})"))?;
            match unit {
                "mm" => bound.mm = number,
                _ => bound.deg = number,
            }
        }
    }
    Ok(perturbation)
}

fn unit_vector(rng: &mut SplitMix64) -> Vector3<f64> {
    let mut uniform = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
    loop {
        let v = Vector3::new(uniform(), uniform(), uniform());
        let n = v.norm();
        if n > 1e-3 && n <= 1.0 {
            return v / n;
        }
    }
}

fn offset(rng: &mut SplitMix64, bound: Bound) -> Pose {
    let t = unit_vector(rng) * bound.mm;
    let axis = Unit::new_normalize(unit_vector(rng));
    let r = UnitQuaternion::from_axis_angle(&axis, bound.deg.to_radians());
    Pose::from_parts(Translation3::from(t), r)
}

/// The offsets of `samples` samples: (tool, base) for each, deterministic.
pub fn sample_offsets(perturbation: &Perturbation, samples: usize) -> Vec<(Pose, Pose)> {
    let mut rng = SplitMix64::new(SEED);
    (0..samples)
        .map(|_| {
            let tool = offset(&mut rng, perturbation.tool);
            let base = offset(&mut rng, perturbation.base);
            (tool, base)
        })
        .collect()
}

/// `robot` with its frames off by (tool, base).
pub fn perturbed(robot: &Robot, tool: &Pose, base: &Pose) -> Robot {
    let mut r = robot.clone();
    r.tool = robot.tool * tool;
    r.base = base * robot.base;
    r
}

/// One perturbed run.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleOutcome {
    /// The tool frame's offset.
    pub tool: Pose,
    /// The base frame's offset.
    pub base: Pose,
    /// Its errors.
    pub errors: usize,
    /// The first error.
    pub first_error: Option<Problem>,
}

/// A motion statement over every perturbed run.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionRobustness {
    /// Its line.
    pub line: u32,
    /// Its span.
    pub span: Span,
    /// Executions over all samples (a statement in a loop runs several times per sample).
    pub runs: usize,
    /// Executions that ran clean.
    pub clean: usize,
    /// The samples in which it ran clean every time.
    pub clean_samples: usize,
    /// Its worst joint-limit margin over all runs.
    pub worst_margin: Option<JointMargin>,
    /// Its worst manipulability over all runs.
    pub worst_manipulability: Option<f64>,
}

/// What `--perturb` found.
#[derive(Debug, Clone, PartialEq)]
pub struct Robustness {
    /// The bounds.
    pub perturbation: Perturbation,
    /// Each sample.
    pub samples: Vec<SampleOutcome>,
    /// Each motion statement, in line order.
    pub motions: Vec<MotionRobustness>,
}

/// Runs the dry run of `options.program` once per sample (in parallel; the result does not
/// depend on the thread count).
#[allow(clippy::too_many_arguments)]
pub fn run_perturbed(
    module: &Module,
    source: &str,
    file_name: &str,
    robot: &Robot,
    cell: &Cell,
    options: &Options,
    perturbation: &Perturbation,
    samples: usize,
) -> Robustness {
    let offsets = sample_offsets(perturbation, samples);
    let reports: Vec<_> = offsets
        .par_iter()
        .map(|(tool, base)| {
            let robot = perturbed(robot, tool, base);
            run(module, source, file_name, &robot, cell, options)
        })
        .collect();
    let mut motions: Vec<MotionRobustness> = Vec::new();
    let mut outcomes = Vec::new();
    for ((tool, base), report) in offsets.iter().zip(&reports) {
        let mut clean_here: Vec<(u32, bool)> = Vec::new();
        for m in &report.motions {
            let entry = match motions.iter_mut().find(|e| e.line == m.line) {
                Some(entry) => entry,
                None => {
                    motions.push(MotionRobustness {
                        line: m.line,
                        span: m.span,
                        runs: 0,
                        clean: 0,
                        clean_samples: 0,
                        worst_margin: None,
                        worst_manipulability: None,
                    });
                    motions.last_mut().expect("pushed")
                }
            };
            entry.runs += 1;
            entry.clean += usize::from(m.clean);
            if let Some(margin) = m.margin
                && entry.worst_margin.is_none_or(|w| margin.margin < w.margin)
            {
                entry.worst_margin = Some(margin);
            }
            if let Some(v) = m.manipulability {
                entry.worst_manipulability =
                    Some(entry.worst_manipulability.map_or(v, |w| w.min(v)));
            }
            match clean_here.iter_mut().find(|(line, _)| *line == m.line) {
                Some((_, all)) => *all &= m.clean,
                None => clean_here.push((m.line, m.clean)),
            }
        }
        for (line, all) in clean_here {
            if all && let Some(entry) = motions.iter_mut().find(|e| e.line == line) {
                entry.clean_samples += 1;
            }
        }
        outcomes.push(SampleOutcome {
            tool: *tool,
            base: *base,
            errors: report.errors(),
            first_error: report
                .problems
                .iter()
                .find(|p| p.severity == Severity::Error)
                .cloned(),
        });
    }
    motions.sort_by_key(|m| m.line);
    Robustness {
        perturbation: *perturbation,
        samples: outcomes,
        motions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spec_reads_both_frames_in_any_order() {
        let p = parse_spec(&["tool=2mm,1deg".into(), "base=0.5deg,5mm".into()]).unwrap();
        assert_eq!(p.tool, Bound { mm: 2.0, deg: 1.0 });
        assert_eq!(p.base, Bound { mm: 5.0, deg: 0.5 });
        let one = parse_spec(&["tool=3mm base=1deg".into()]).unwrap();
        assert_eq!(one.tool, Bound { mm: 3.0, deg: 0.0 });
        assert_eq!(one.base, Bound { mm: 0.0, deg: 1.0 });
        for bad in ["tool=2", "hand=2mm", "tool", "tool=-1mm", "tool=2cm"] {
            assert!(parse_spec(&[bad.into()]).is_err(), "{bad}");
        }
    }

    #[test]
    fn samples_lie_on_the_bounds_and_repeat() {
        let p = Perturbation {
            tool: Bound { mm: 2.0, deg: 1.0 },
            base: Bound { mm: 5.0, deg: 0.5 },
        };
        let a = sample_offsets(&p, 16);
        assert_eq!(a, sample_offsets(&p, 16));
        for (tool, base) in &a {
            assert!((tool.translation.vector.norm() - 2.0).abs() < 1e-12);
            assert!((tool.rotation.angle().to_degrees() - 1.0).abs() < 1e-9);
            assert!((base.translation.vector.norm() - 5.0).abs() < 1e-12);
            assert!((base.rotation.angle().to_degrees() - 0.5).abs() < 1e-9);
        }
        // Different directions from sample to sample.
        assert!((a[0].0.translation.vector - a[1].0.translation.vector).norm() > 1e-3);
    }
}

//! Rigid kinematics (MODEL.md §2, §11): exact derivatives against finite differences of
//! the pose, the paper trajectories' limb-length ranges, and the stroke check.

use std::path::Path;

use kedsweep::mechanism::geometry::Geometry;
use kedsweep::mechanism::kinematics::{Pose, pose};
use kedsweep::mechanism::params::MechanismParams;
use kedsweep::mechanism::presets::{TrajectoryText, paper_trajectories};
use kedsweep::mechanism::trajectory::Trajectory;
use kedsweep::study::{LoadOptions, Study};
use kedsweep::vec3::{self, V3};

fn at(geometry: &Geometry, trajectory: &Trajectory, t: f64) -> Pose {
    pose(geometry, t, &trajectory.jets(t))
}

fn trajectories() -> Vec<Trajectory> {
    let mut all: Vec<Trajectory> = paper_trajectories()
        .iter()
        .map(|(n, t)| Trajectory::parse(n, t).unwrap())
        .collect();
    let user = TrajectoryText::new(
        "1.2 + 0.02*sin(2*pi*t)",
        "0.1*sin(pi*t)",
        "0.05*sin(2*pi*t)^2",
        "0.02*sin(pi*t) + 0.01*t^2",
        "0.03*cos(3*t)",
    );
    all.push(Trajectory::parse("user", &user).unwrap());
    all
}

/// Central difference with step h = 1e-5: its truncation error h^2 f(3)/6 is about 1e-10
/// here (with h = 1e-4 it reached 1e-8, the tolerance itself, on the user trajectory) and
/// its round-off eps |f| / h about 1e-11: both far below the 1e-6 relative of MODEL.md §11.
const H: f64 = 1e-5;
const TOL: f64 = 1e-6;

fn close(exact: V3, fd: V3, what: &str) {
    let scale = vec3::norm(exact).max(vec3::norm(fd)).max(1e-6);
    let err = vec3::norm(vec3::sub(exact, fd));
    assert!(
        err <= TOL * scale,
        "{what}: exact {exact:?} vs finite difference {fd:?}"
    );
}

fn fd(f: impl Fn(f64) -> V3, t: f64) -> V3 {
    vec3::scale(0.5 / H, vec3::sub(f(t + H), f(t - H)))
}

#[test]
fn exact_derivatives_match_finite_differences_of_the_pose() {
    let geometry = Geometry::new(&MechanismParams::default());
    for trajectory in trajectories() {
        for t in [0.05, 0.3, 0.61, 0.95] {
            let p = at(&geometry, &trajectory, t);
            let name = &trajectory.name;
            let pl = |t| at(&geometry, &trajectory, t).platform;
            close(
                p.platform.velocity,
                fd(|t| pl(t).position, t),
                &format!("{name} ċ"),
            );
            close(
                p.platform.acceleration,
                fd(|t| pl(t).velocity, t),
                &format!("{name} c̈"),
            );
            // [ω]× = Ṙ Rᵀ from a difference of R.
            let (rp, rm) = (pl(t + H).rotation, pl(t - H).rotation);
            let mut r_dot = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    r_dot[i][j] = (rp[i][j] - rm[i][j]) / (2.0 * H);
                }
            }
            let w = vec3::mat_mul(&r_dot, &vec3::transpose(&p.platform.rotation));
            close(
                p.platform.angular_velocity,
                [w[2][1], w[0][2], w[1][0]],
                &format!("{name} ω"),
            );
            close(
                p.platform.angular_acceleration,
                fd(|t| pl(t).angular_velocity, t),
                &format!("{name} ω̇"),
            );
            for i in 0..5 {
                let limb = |t| at(&geometry, &trajectory, t).limbs[i].clone();
                let l = &p.limbs[i];
                let what = format!("{name} limb {}", i + 1);
                close(
                    [l.length_rate; 3],
                    [fd(|t| [limb(t).length; 3], t)[0]; 3],
                    &format!("{what} l̇"),
                );
                close(
                    [l.length_acceleration; 3],
                    [fd(|t| [limb(t).length_rate; 3], t)[0]; 3],
                    &format!("{what} l̈"),
                );
                close(l.axis_rate, fd(|t| limb(t).axis, t), &format!("{what} ė"));
                close(
                    l.axis_acceleration,
                    fd(|t| limb(t).axis_rate, t),
                    &format!("{what} ë"),
                );
                close(
                    l.angular_acceleration,
                    fd(|t| limb(t).angular_velocity, t),
                    &format!("{what} ω̇"),
                );
                // The frame is orthonormal and right-handed, x along the limb.
                let [x, y, z] = l.frame;
                assert!((vec3::dot(x, y)).abs() < 1e-14 && (vec3::dot(y, z)).abs() < 1e-14);
                assert!(vec3::norm(vec3::sub(vec3::cross(x, y), z)) < 1e-14 && x == l.axis);
            }
        }
    }
}

#[test]
fn paper_trajectories_stay_in_the_stroke_with_the_lengths_of_model_md() {
    let geometry = Geometry::new(&MechanismParams::default());
    let expected = [
        ("eq21", 1.239, 1.420),
        ("eq22", 1.035, 1.227),
        ("eq23", 1.297, 1.458),
    ];
    for ((name, text), (expected_name, lo, hi)) in paper_trajectories().iter().zip(expected) {
        assert_eq!(*name, expected_name);
        let trajectory = Trajectory::parse(name, text).unwrap();
        let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
        for n in 0..=10_000 {
            for limb in at(&geometry, &trajectory, n as f64 * 1e-4).limbs {
                min = min.min(limb.length);
                max = max.max(limb.length);
            }
        }
        // MODEL.md §11 prints the ranges to the millimetre.
        assert!(
            (min - lo).abs() < 5e-4 && (max - hi).abs() < 5e-4,
            "{name}: {min:.4}–{max:.4} m"
        );
        let (s_lo, s_hi) = geometry.stroke();
        assert!(min > s_lo && max < s_hi);
    }
}

#[test]
fn a_trajectory_that_leaves_the_stroke_is_a_study_error() {
    let text = "name = \"x\"\n[trajectories.far]\nx = \"1.2 + 0.5*t\"\ny = 0\nz = 0\n[[grid]]\ntrajectory = [\"eq21\", \"far\"]\n";
    let err =
        Study::from_text(Path::new("far.toml"), text.into(), &LoadOptions::default()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "far.toml:7:23: grid[0].trajectory[1]: trajectory \"far\" leaves the limb stroke: limb 1 is \
         1.64003335408 m long at t = 0.6681 s\n  valid: a trajectory whose limb lengths stay within \
         max(l_p, l_c) = 0.88 m ≤ l ≤ l_c + l_p = 1.64 m at every step time, or \
         simulation.duration ≤ 0.668 s (the longest that stays inside)"
    );
    // The same trajectory over a shorter duration stays inside.
    let short = text.replace("[[grid]]", "[simulation]\nduration = 0.6\n[[grid]]");
    assert!(Study::from_text(Path::new("far.toml"), short, &LoadOptions::default()).is_ok());
}

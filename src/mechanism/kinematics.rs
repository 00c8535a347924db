//! Exact rigid kinematics (MODEL.md §1, §2, §6): from the pose jets, the platform's
//! position, orientation, angular velocity and acceleration, and for every limb its
//! length, axis and their first and second derivatives, its angular velocity and
//! acceleration, and its frame. Inverse kinematics of the 5-DOF pose (γ ≡ 0).

use super::geometry::{Geometry, LIMBS};
use super::trajectory::{PoseJets, Trajectory};
use crate::vec3::{self, M3, V3, add, cross, dot, mat_vec, scale, sub};

/// The platform's rigid motion at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatformMotion {
    /// Centre c, m (and its derivatives).
    pub position: V3,
    pub velocity: V3,
    pub acceleration: V3,
    /// R = Rz(α) Ry(β), {B} → {A}.
    pub rotation: M3,
    /// ω from `Ṙ Rᵀ = [ω]×`, rad/s.
    pub angular_velocity: V3,
    /// ω̇ from `R̈ Rᵀ = [ω̇]× + [ω]×[ω]×`, rad/s².
    pub angular_acceleration: V3,
}

/// One limb's rigid motion at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct LimbMotion {
    /// l_i, l̇_i, l̈_i (m, m/s, m/s²).
    pub length: f64,
    pub length_rate: f64,
    pub length_acceleration: f64,
    /// e_i, ė_i, ë_i.
    pub axis: V3,
    pub axis_rate: V3,
    pub axis_acceleration: V3,
    /// ω_i = e_i × ė_i, ω̇_i = e_i × ë_i.
    pub angular_velocity: V3,
    pub angular_acceleration: V3,
    /// Platform joint offset s_i = R p_i in {A}.
    pub joint_offset: V3,
    /// Limb frame T_i = [x_i y_i z_i], local → {A}: `frame[k]` is the k-th axis.
    pub frame: [V3; 3],
}

impl LimbMotion {
    /// Rigid acceleration of cylinder material at distance s from the base joint.
    pub fn cylinder_acceleration(&self, s: f64) -> V3 {
        scale(s, self.axis_acceleration)
    }

    /// Rigid acceleration of piston material at distance s from the base joint:
    /// `s ë + l̈ e + 2 l̇ ė`.
    pub fn piston_acceleration(&self, s: f64) -> V3 {
        add(
            scale(s, self.axis_acceleration),
            add(
                scale(self.length_acceleration, self.axis),
                scale(2.0 * self.length_rate, self.axis_rate),
            ),
        )
    }
}

/// The whole mechanism's rigid motion at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub time: f64,
    pub platform: PlatformMotion,
    pub limbs: [LimbMotion; LIMBS],
}

/// Inverse kinematics with exact derivatives from the pose jets of X, Y, Z, α, β.
pub fn pose(geometry: &Geometry, time: f64, jets: &PoseJets) -> Pose {
    let [x, y, z, alpha, beta] = jets;
    let position = [x[0], y[0], z[0]];
    let velocity = [x[1], y[1], z[1]];
    let acceleration = [x[2], y[2], z[2]];
    let rz = vec3::rot_z(alpha[0]);
    let rotation = vec3::mat_mul(&rz, &vec3::rot_y(beta[0]));
    // Ṙ = (α̇ [e_z]× + β̇ [Rz e_y]×) R, so ω = α̇ e_z + β̇ Rz e_y.
    let ez = [0.0, 0.0, 1.0];
    let ey_turned = mat_vec(&rz, [0.0, 1.0, 0.0]);
    let angular_velocity = add(scale(alpha[1], ez), scale(beta[1], ey_turned));
    // d/dt (Rz e_y) = α̇ e_z × Rz e_y.
    let angular_acceleration = add(
        add(scale(alpha[2], ez), scale(beta[2], ey_turned)),
        scale(beta[1] * alpha[1], cross(ez, ey_turned)),
    );
    let platform = PlatformMotion {
        position,
        velocity,
        acceleration,
        rotation,
        angular_velocity,
        angular_acceleration,
    };
    let limbs = std::array::from_fn(|i| limb(geometry, i, &platform));
    Pose {
        time,
        platform,
        limbs,
    }
}

fn limb(geometry: &Geometry, i: usize, p: &PlatformMotion) -> LimbMotion {
    let (w, wd) = (p.angular_velocity, p.angular_acceleration);
    let s = mat_vec(&p.rotation, geometry.platform_joints[i]);
    let s_dot = cross(w, s);
    let s_ddot = add(cross(wd, s), cross(w, s_dot));
    let l_vec = sub(add(p.position, s), geometry.base_joints[i]);
    let l_dot_vec = add(p.velocity, s_dot);
    let l_ddot_vec = add(p.acceleration, s_ddot);
    let length = vec3::norm(l_vec);
    let e = scale(1.0 / length, l_vec);
    let length_rate = dot(e, l_dot_vec);
    // L̇ = l̇ e + l ė; L̈ = l̈ e + 2 l̇ ė + l ë.
    let e_dot = scale(1.0 / length, sub(l_dot_vec, scale(length_rate, e)));
    let length_acceleration = dot(e_dot, l_dot_vec) + dot(e, l_ddot_vec);
    let e_ddot = scale(
        1.0 / length,
        sub(
            sub(l_ddot_vec, scale(length_acceleration, e)),
            scale(2.0 * length_rate, e_dot),
        ),
    );
    let t = geometry.base_tangents[i];
    let y_axis = vec3::normalise(sub(t, scale(dot(t, e), e)));
    LimbMotion {
        length,
        length_rate,
        length_acceleration,
        axis: e,
        axis_rate: e_dot,
        axis_acceleration: e_ddot,
        angular_velocity: cross(e, e_dot),
        angular_acceleration: cross(e, e_ddot),
        joint_offset: s,
        frame: [e, y_axis, cross(e, y_axis)],
    }
}

/// A limb leaving its stroke.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeViolation {
    /// Limb number, 1..=5.
    pub limb: usize,
    pub time: f64,
    pub length: f64,
    pub allowed: (f64, f64),
}

/// The first step time at which a limb leaves the stroke, if any.
pub fn stroke_violation(
    geometry: &Geometry,
    trajectory: &Trajectory,
    times: impl Iterator<Item = f64>,
) -> Option<StrokeViolation> {
    let (lo, hi) = geometry.stroke();
    for t in times {
        let pose = pose(geometry, t, &trajectory.jets(t));
        for (i, limb) in pose.limbs.iter().enumerate() {
            // A hair of tolerance for lengths exactly at the stroke's ends.
            if !(limb.length >= lo * (1.0 - 1e-12) && limb.length <= hi * (1.0 + 1e-12)) {
                return Some(StrokeViolation {
                    limb: i + 1,
                    time: t,
                    length: limb.length,
                    allowed: (lo, hi),
                });
            }
        }
    }
    None
}

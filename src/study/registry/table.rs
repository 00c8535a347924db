//! The parameter table: one entry per case parameter, in the order `plan --json` lists
//! them. A flat table, long by nature.

use super::{Access, Check, DampingUse, Identity, Param, damping_mode_name};
use crate::fem::damping::DampingMode;
use crate::solve::settings::{Initial, Solver};
use crate::study::params::ModelKind;
use crate::study::value::Value;

fn real(v: &Value) -> f64 {
    match v {
        Value::Real(x) => *x,
        Value::Integer(i) => *i as f64,
        _ => f64::NAN,
    }
}

fn integer(v: &Value) -> i64 {
    if let Value::Integer(i) = v { *i } else { 0 }
}

fn text(v: &Value) -> String {
    if let Value::Text(s) = v {
        s.clone()
    } else {
        String::new()
    }
}

fn reals(v: &Value) -> Vec<f64> {
    if let Value::Reals(x) = v {
        x.clone()
    } else {
        Vec::new()
    }
}

const MECH: Option<ModelKind> = Some(ModelKind::Mechanism);
const DUFF: Option<ModelKind> = Some(ModelKind::Duffing);

/// Declares a real-valued parameter stored at `$($field).+` of `CaseParams`.
/// With `; $identity, $use` after the field: a damping parameter, how it enters the case
/// id and in which damping modes it means something.
macro_rules! real_param {
    ($path:expr, $toml:expr, $model:expr, $check:expr, $unit:expr, $doc:expr, $($field:ident).+) => {
        real_param!($path, $toml, $model, $check, $unit, $doc, $($field).+; Identity::Value, None)
    };
    ($path:expr, $toml:expr, $model:expr, $check:expr, $unit:expr, $doc:expr, $($field:ident).+;
     $identity:expr, $damping:expr) => {
        Param {
            path: $path, toml_path: $toml, model: $model, check: $check, unit: $unit,
            doc: $doc, identity: $identity, damping: $damping, derived: None,
            access: Access::Field {
                get: |p| Value::Real(p.$($field).+),
                set: |p, v| p.$($field).+ = real(&v),
            },
        }
    };
}

/// Declares a material constant set over the named material's, `mechanism.$name`: it
/// enters the case id through the material constants it gives.
macro_rules! material_override {
    ($name:ident, $unit:expr, $doc:expr) => {
        Param {
            path: concat!("mechanism.", stringify!($name)),
            toml_path: concat!("mechanism.", stringify!($name)),
            model: MECH,
            check: Check::Positive,
            unit: $unit,
            doc: concat!($doc, " (default: the material's)"),
            identity: Identity::Resolved,
            damping: None,
            derived: Some(|p| p.mechanism.material_override.$name.is_none()),
            access: Access::Field {
                get: |p| Value::Real(p.mechanism.material_override.$name.unwrap_or(f64::NAN)),
                set: |p, v| p.mechanism.material_override.$name = Some(real(&v)),
            },
        }
    };
}

const FIXED: &[DampingMode] = &[DampingMode::Rayleigh];
const RATIO: &[DampingMode] = &[DampingMode::Rayleigh, DampingMode::Modal];
const COEFFICIENTS: &[DampingMode] = &[DampingMode::Coefficients];
const MODAL: &[DampingMode] = &[DampingMode::Modal];

/// Every case parameter.
pub static PARAMS: &[Param] = &[
    Param {
        path: "trajectory",
        toml_path: "mechanism.trajectory",
        model: MECH,
        check: Check::Name,
        unit: "",
        doc: "trajectory name",
        identity: Identity::Resolved,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Text(p.mechanism.trajectory.clone()),
            set: |p, v| p.mechanism.trajectory = text(&v),
        },
    },
    real_param!(
        "mechanism.trajectory_time_scale",
        "mechanism.trajectory_time_scale",
        MECH,
        Check::Range {
            lo: 0.0,
            hi: 1e3,
            open_lo: true
        },
        "",
        "time scale s of the trajectory: the motion run s times faster, x(s·t)",
        mechanism.trajectory_time_scale;
        Identity::Resolved,
        None
    ),
    real_param!(
        "mechanism.trajectory_amplitude",
        "mechanism.trajectory_amplitude",
        MECH,
        Check::Range {
            lo: 0.0,
            hi: 1e3,
            open_lo: false
        },
        "",
        "amplitude factor a of the trajectory: its deviation from the start pose scaled by a",
        mechanism.trajectory_amplitude;
        Identity::Resolved,
        None
    ),
    Param {
        path: "material",
        toml_path: "mechanism.material",
        model: MECH,
        check: Check::Name,
        unit: "",
        doc: "limb material name",
        identity: Identity::Resolved,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Text(p.mechanism.material.clone()),
            set: |p, v| p.mechanism.material = text(&v),
        },
    },
    material_override!(youngs_modulus, "Pa", "Young's modulus E of the limbs"),
    material_override!(shear_modulus, "Pa", "shear modulus G of the limbs"),
    material_override!(density, "kg/m³", "density ρ of the limbs"),
    material_override!(yield_strength, "Pa", "yield strength σ_y of the limbs"),
    real_param!(
        "diameter",
        "mechanism.diameter",
        MECH,
        Check::Positive,
        "m",
        "limb section diameter",
        mechanism.diameter
    ),
    Param {
        path: "piston_diameter",
        toml_path: "mechanism.piston_diameter",
        model: MECH,
        check: Check::Positive,
        unit: "m",
        doc: "piston section diameter (default: diameter)",
        identity: Identity::Value,
        damping: None,
        derived: Some(|p| p.mechanism.piston_diameter.is_none()),
        access: Access::Field {
            get: |p| Value::Real(p.mechanism.effective_piston_diameter()),
            set: |p, v| p.mechanism.piston_diameter = Some(real(&v)),
        },
    },
    real_param!(
        "platform_mass",
        "mechanism.platform_mass",
        MECH,
        Check::Positive,
        "kg",
        "platform mass m_0",
        mechanism.platform_mass
    ),
    Param {
        path: "mechanism.platform_inertia",
        toml_path: "mechanism.platform_inertia",
        model: MECH,
        check: Check::Reals(9),
        unit: "kg·m²",
        doc: "platform inertia I_B, row-major (default: the paper's, scaled by mass)",
        identity: Identity::Value,
        damping: None,
        derived: Some(|p| p.mechanism.platform_inertia.is_none()),
        access: Access::Field {
            get: |p| Value::Reals(p.mechanism.effective_platform_inertia().to_vec()),
            set: |p, v| p.mechanism.platform_inertia = reals(&v).try_into().ok(),
        },
    },
    real_param!(
        "mechanism.base_radius_upu",
        "mechanism.base_radius_upu",
        MECH,
        Check::Positive,
        "m",
        "base joint radius of the UPU limb",
        mechanism.base_radius_upu
    ),
    real_param!(
        "mechanism.base_radius_ups",
        "mechanism.base_radius_ups",
        MECH,
        Check::Positive,
        "m",
        "base joint radius of the UPS limbs",
        mechanism.base_radius_ups
    ),
    real_param!(
        "mechanism.platform_radius",
        "mechanism.platform_radius",
        MECH,
        Check::Positive,
        "m",
        "platform joint radius",
        mechanism.platform_radius
    ),
    Param {
        path: "mechanism.base_angles_deg",
        toml_path: "mechanism.base_angles_deg",
        model: MECH,
        check: Check::Reals(5),
        unit: "degrees",
        doc: "base joint angles φ_1..φ_5",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Reals(p.mechanism.base_angles_deg.clone()),
            set: |p, v| p.mechanism.base_angles_deg = reals(&v),
        },
    },
    Param {
        path: "mechanism.platform_angles_deg",
        toml_path: "mechanism.platform_angles_deg",
        model: MECH,
        check: Check::Reals(5),
        unit: "degrees",
        doc: "platform joint angles ψ_1..ψ_5",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Reals(p.mechanism.platform_angles_deg.clone()),
            set: |p, v| p.mechanism.platform_angles_deg = reals(&v),
        },
    },
    real_param!(
        "mechanism.cylinder_length",
        "mechanism.cylinder_length",
        MECH,
        Check::Positive,
        "m",
        "cylinder length l_c",
        mechanism.cylinder_length
    ),
    real_param!(
        "mechanism.piston_length",
        "mechanism.piston_length",
        MECH,
        Check::Positive,
        "m",
        "piston length l_p",
        mechanism.piston_length
    ),
    Param {
        path: "mechanism.cylinder_elements",
        toml_path: "mechanism.cylinder_elements",
        model: MECH,
        check: Check::Integer { lo: 1, hi: 200 },
        unit: "",
        doc: "beam elements on the cylinder n_c",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Integer(p.mechanism.cylinder_elements),
            set: |p, v| p.mechanism.cylinder_elements = integer(&v),
        },
    },
    Param {
        path: "mechanism.piston_elements",
        toml_path: "mechanism.piston_elements",
        model: MECH,
        check: Check::Integer { lo: 1, hi: 200 },
        unit: "",
        doc: "beam elements on the exposed piston n_p",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Integer(p.mechanism.piston_elements),
            set: |p, v| p.mechanism.piston_elements = integer(&v),
        },
    },
    Param {
        identity: Identity::Excluded,
        damping: None,
        derived: None,
        ..real_param!(
            "mechanism.validity_limit",
            "mechanism.validity_limit",
            MECH,
            Check::Range {
                lo: 0.0,
                hi: 1.0,
                open_lo: true
            },
            "",
            "largest platform-joint displacement as a fraction of the shortest limb",
            mechanism.validity_limit
        )
    },
    Param {
        identity: Identity::Excluded,
        damping: None,
        derived: None,
        ..real_param!(
            "mechanism.rotation_limit",
            "mechanism.rotation_limit",
            MECH,
            Check::Positive,
            "rad",
            "largest platform rotation |θ_0| of a valid case",
            mechanism.rotation_limit
        )
    },
    real_param!(
        "duffing.mass",
        "duffing.mass",
        DUFF,
        Check::Positive,
        "kg",
        "mass m",
        duffing.mass
    ),
    real_param!(
        "duffing.damping",
        "duffing.damping",
        DUFF,
        Check::NonNegative,
        "N·s/m",
        "viscous damping c",
        duffing.damping
    ),
    real_param!(
        "duffing.linear_stiffness",
        "duffing.linear_stiffness",
        DUFF,
        Check::Finite,
        "N/m",
        "linear stiffness k1",
        duffing.linear_stiffness
    ),
    real_param!(
        "duffing.cubic_stiffness",
        "duffing.cubic_stiffness",
        DUFF,
        Check::Finite,
        "N/m³",
        "cubic stiffness k3",
        duffing.cubic_stiffness
    ),
    real_param!(
        "duffing.forcing_amplitude",
        "duffing.forcing_amplitude",
        DUFF,
        Check::Finite,
        "N",
        "forcing amplitude F",
        duffing.forcing_amplitude
    ),
    real_param!(
        "duffing.forcing_frequency",
        "duffing.forcing_frequency",
        DUFF,
        Check::Positive,
        "rad/s",
        "forcing frequency Ω",
        duffing.forcing_frequency
    ),
    real_param!(
        "duffing.initial_displacement",
        "duffing.initial_displacement",
        DUFF,
        Check::Finite,
        "m",
        "x(0)",
        duffing.initial_displacement
    ),
    real_param!(
        "duffing.initial_velocity",
        "duffing.initial_velocity",
        DUFF,
        Check::Finite,
        "m/s",
        "x'(0)",
        duffing.initial_velocity
    ),
    real_param!(
        "simulation.duration",
        "simulation.duration",
        None,
        Check::Positive,
        "s",
        "simulated time",
        simulation.duration
    ),
    real_param!(
        "simulation.dt",
        "simulation.dt",
        None,
        Check::Positive,
        "s",
        "Newmark time step",
        simulation.dt
    ),
    real_param!(
        "simulation.time_unit",
        "simulation.time_unit",
        None,
        Check::Positive,
        "s",
        "time unit with frozen matrices, a whole multiple of dt",
        simulation.time_unit
    ),
    real_param!(
        "simulation.newmark_gamma",
        "simulation.newmark_gamma",
        None,
        Check::Range {
            lo: 0.0,
            hi: 1.0,
            open_lo: false
        },
        "",
        "Newmark γ (λ1)",
        simulation.newmark_gamma
    ),
    real_param!(
        "simulation.newmark_beta",
        "simulation.newmark_beta",
        None,
        Check::Range {
            lo: 0.0,
            hi: 0.5,
            open_lo: true
        },
        "",
        "Newmark β (λ2)",
        simulation.newmark_beta
    ),
    Param {
        path: "simulation.initial",
        toml_path: "simulation.initial",
        model: None,
        check: Check::OneOf(&["static", "rest"]),
        unit: "",
        doc: "initial state",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| {
                Value::Text(match p.simulation.initial {
                    Initial::Static => "static".into(),
                    Initial::Rest => "rest".into(),
                })
            },
            set: |p, v| {
                p.simulation.initial = if text(&v) == "rest" {
                    Initial::Rest
                } else {
                    Initial::Static
                }
            },
        },
    },
    Param {
        path: "simulation.nonlinear",
        toml_path: "simulation.nonlinear",
        model: None,
        check: Check::Bool,
        unit: "",
        doc: "geometric nonlinearity of the limbs",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Bool(p.simulation.nonlinear),
            set: |p, v| p.simulation.nonlinear = v == Value::Bool(true),
        },
    },
    Param {
        path: "simulation.stop_on_yield",
        toml_path: "simulation.stop_on_yield",
        model: MECH,
        check: Check::Bool,
        unit: "",
        doc: "end a case at its first limb yield (docs/MODEL.md §4, Stresses)",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Bool(p.simulation.stop_on_yield),
            set: |p, v| p.simulation.stop_on_yield = v == Value::Bool(true),
        },
    },
    Param {
        path: "simulation.gravity",
        toml_path: "simulation.gravity",
        model: MECH,
        check: Check::Reals(3),
        unit: "m/s²",
        doc: "gravity in {A}, x along the base normal",
        identity: Identity::Value,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Reals(p.simulation.gravity.clone()),
            set: |p, v| p.simulation.gravity = reals(&v),
        },
    },
    Param {
        path: "simulation.gravity_magnitude",
        toml_path: "simulation.gravity_magnitude",
        model: MECH,
        check: Check::NonNegative,
        unit: "m/s²",
        doc: "|g|, set over the length of simulation.gravity (its direction kept)",
        // It enters the case id through the gravity vector it gives
        // (`study::identity::case_id`).
        identity: Identity::Resolved,
        damping: None,
        derived: Some(|p| p.simulation.gravity_magnitude.is_none()),
        access: Access::Field {
            get: |p| Value::Real(p.simulation.gravity_length()),
            set: |p, v| p.simulation.gravity_magnitude = Some(real(&v)),
        },
    },
    Param {
        path: "simulation.max_wall_time",
        toml_path: "simulation.max_wall_time",
        model: None,
        check: Check::Positive,
        unit: "s",
        doc: "wall-clock limit per case (none by default); a case over it ends as `timeout`",
        // Whether a case finishes, not what it computes: outside the case id and free to
        // differ when a run is extended (`run --retry timeout` with a larger limit
        // replaces the row).
        identity: Identity::Limit,
        damping: None,
        derived: Some(|p| p.simulation.max_wall_time.is_none()),
        access: Access::Field {
            get: |p| Value::Real(p.simulation.max_wall_time.unwrap_or(f64::INFINITY)),
            set: |p, v| p.simulation.max_wall_time = Some(real(&v)),
        },
    },
    Param {
        path: "simulation.solver",
        toml_path: "simulation.solver",
        model: None,
        check: Check::OneOf(&["sparse", "dense"]),
        unit: "",
        doc: "linear solver",
        identity: Identity::Excluded,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| {
                Value::Text(match p.simulation.solver {
                    Solver::Sparse => "sparse".into(),
                    Solver::Dense => "dense".into(),
                })
            },
            set: |p, v| {
                p.simulation.solver = if text(&v) == "dense" {
                    Solver::Dense
                } else {
                    Solver::Sparse
                }
            },
        },
    },
    Param {
        path: "damping.mode",
        toml_path: "damping.mode",
        model: MECH,
        check: Check::OneOf(&["rayleigh", "coefficients", "modal"]),
        unit: "",
        doc: "how Rayleigh damping is given",
        identity: Identity::Rayleigh,
        damping: None,
        derived: None,
        access: Access::Field {
            get: |p| Value::Text(damping_mode_name(p.damping.mode).into()),
            set: |p, v| {
                p.damping.mode = match text(&v).as_str() {
                    "coefficients" => DampingMode::Coefficients,
                    "modal" => DampingMode::Modal,
                    _ => DampingMode::Rayleigh,
                }
            },
        },
    },
    real_param!(
        "damping.ratio",
        "damping.ratio",
        MECH,
        Check::Range {
            lo: 0.0,
            hi: 1.0,
            open_lo: false
        },
        "",
        "damping ratio ζ",
        damping.ratio;
        Identity::Rayleigh,
        Some(DampingUse {
            modes: RATIO,
            hint: "damping.ratio applies to modes \"rayleigh\" and \"modal\"",
        })
    ),
    real_param!(
        "damping.frequency_a_hz",
        "damping.frequency_a_hz",
        MECH,
        Check::Positive,
        "Hz",
        "first fixed Rayleigh frequency",
        damping.frequency_a_hz;
        Identity::Rayleigh,
        Some(DampingUse {
            modes: FIXED,
            hint: "set damping.mode = \"rayleigh\" to damp at two fixed frequencies",
        })
    ),
    real_param!(
        "damping.frequency_b_hz",
        "damping.frequency_b_hz",
        MECH,
        Check::Positive,
        "Hz",
        "second fixed Rayleigh frequency",
        damping.frequency_b_hz;
        Identity::Rayleigh,
        Some(DampingUse {
            modes: FIXED,
            hint: "set damping.mode = \"rayleigh\" to damp at two fixed frequencies",
        })
    ),
    real_param!(
        "damping.a_m",
        "damping.a_m",
        MECH,
        Check::NonNegative,
        "1/s",
        "mass-proportional coefficient a_M",
        damping.a_m;
        Identity::Rayleigh,
        Some(DampingUse {
            modes: COEFFICIENTS,
            hint: "set damping.mode = \"coefficients\" to give a_m and a_k",
        })
    ),
    real_param!(
        "damping.a_k",
        "damping.a_k",
        MECH,
        Check::NonNegative,
        "s",
        "stiffness-proportional coefficient a_K",
        damping.a_k;
        Identity::Rayleigh,
        Some(DampingUse {
            modes: COEFFICIENTS,
            hint: "set damping.mode = \"coefficients\" to give a_m and a_k",
        })
    ),
    real_param!(
        "damping.f_min_hz",
        "damping.f_min_hz",
        MECH,
        Check::NonNegative,
        "Hz",
        "lowest natural frequency counted by modal damping",
        damping.f_min_hz;
        Identity::Value,
        Some(DampingUse {
            modes: MODAL,
            hint: "set damping.mode = \"modal\" to use f_min_hz",
        })
    ),
];

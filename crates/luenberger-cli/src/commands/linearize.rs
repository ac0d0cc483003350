//! `luenberger linearize ROBOT.urdf --q0 ...`: the joint-space linearization of a URDF robot at an
//! operating point, `ẋ = A x + B u`, `y = C x`, state `[q; q̇]`, input τ, in deviation
//! coordinates (luenberger-robot, exact analytic derivatives).

use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::DVector;
use luenberger_robot::{
    linearize, load_urdf_file, Damping, Linearization, LinearizeOptions, LockReason, MimicMode, ModelOptions,
    Tau0Source, Workspace,
};
use std::path::PathBuf;

/// Arguments of `luenberger linearize`.
#[derive(Debug, Args)]
pub struct LinearizeArgs {
    /// The robot's URDF file.
    pub urdf: PathBuf,
    /// Joint positions of the modelled joints, comma separated, in state order (tree order).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
    pub q0: Vec<f64>,
    /// Joint velocities (default zero).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub qd0: Option<Vec<f64>>,
    /// Joint forces (default gravity compensation g(q0), an equilibrium when q̇0 = 0).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub tau0: Option<Vec<f64>>,
    /// Modelled joints by name, comma separated (default every movable non-mimic joint).
    #[arg(long, value_delimiter = ',')]
    pub joints: Option<Vec<String>>,
    /// Locked joints `name=value,...` (others not modelled are locked at 0 clamped into limits).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub lock: Vec<String>,
    /// Measured joints by name (rows of C; default all modelled joints).
    #[arg(long, value_delimiter = ',')]
    pub measured: Option<Vec<String>>,
    /// Mimic joints: `follow` their leader (default) or `lock` them.
    #[arg(long, default_value = "follow")]
    pub mimic: String,
    /// Gravity vector in the base frame, `x,y,z` in m/s² (default 0,0,-9.81).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub gravity: Option<Vec<f64>>,
    /// Leave the URDF viscous damping out of the model (rigid-body terms only).
    #[arg(long)]
    pub rigid_body: bool,
    /// Print JSON instead of the human report.
    #[arg(long)]
    pub json: bool,
}

/// Parses `name=value` lock entries.
pub fn parse_lock(entries: &[String]) -> Result<Vec<(String, f64)>, String> {
    entries
        .iter()
        .filter(|e| !e.trim().is_empty())
        .map(|e| {
            let (name, value) =
                e.split_once('=').ok_or_else(|| format!("lock entry `{e}` is not of the form name=value"))?;
            let v: f64 =
                value.trim().parse().map_err(|_| format!("lock entry `{e}`: `{value}` is not a number"))?;
            Ok((name.trim().to_string(), v))
        })
        .collect()
}

/// Parses a mimic mode name.
pub fn parse_mimic(name: &str) -> Result<MimicMode, String> {
    match name {
        "follow" => Ok(MimicMode::Follow),
        "lock" => Ok(MimicMode::Lock),
        other => Err(format!("unknown mimic mode `{other}`; expected `follow` or `lock`")),
    }
}

/// Parses a gravity vector.
pub fn parse_gravity(g: Option<&[f64]>) -> Result<[f64; 3], String> {
    match g {
        None => Ok([0.0, 0.0, -9.81]),
        Some([x, y, z]) => Ok([*x, *y, *z]),
        Some(other) => Err(format!("gravity needs 3 components (x, y, z), got {}", other.len())),
    }
}

/// Runs the subcommand.
pub fn run(args: &LinearizeArgs) -> Result<(), CliError> {
    let options = ModelOptions {
        joints: args.joints.clone(),
        lock: parse_lock(&args.lock).map_err(CliError::Usage)?,
        mimic: parse_mimic(&args.mimic).map_err(CliError::Usage)?,
        gravity: parse_gravity(args.gravity.as_deref()).map_err(CliError::Usage)?,
    };
    let model = load_urdf_file(&args.urdf, &options).map_err(|e| robot_error(&args.urdf, e))?;
    let mut ws = Workspace::new(&model);
    let lin_opts = LinearizeOptions {
        qd0: args.qd0.clone().map(DVector::from_vec),
        tau0: args.tau0.clone().map(DVector::from_vec),
        measured: args.measured.clone(),
        damping: if args.rigid_body { Damping::RigidBody } else { Damping::Viscous },
    };
    let lin = linearize(&model, &mut ws, &DVector::from_vec(args.q0.clone()), &lin_opts)
        .map_err(|e| robot_error(&args.urdf, e))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(&lin)).map_err(|e| CliError::Internal(e.to_string()))?
        );
        return Ok(());
    }
    print_report(args, &lin);
    Ok(())
}

fn robot_error(path: &std::path::Path, e: luenberger_robot::RobotError) -> CliError {
    CliError::Usage(format!("{}: {e}", path.display()))
}

/// The machine-readable result.
pub fn to_json(lin: &Linearization) -> serde_json::Value {
    serde_json::json!({
        "coordinates": lin.coordinates,
        "measured": lin.measured,
        "equilibrium": lin.equilibrium,
        "drift_norm_inf": lin.drift_norm_inf,
        "tau0_source": match lin.tau0_source {
            Tau0Source::GravityCompensation => "gravity_compensation",
            Tau0Source::Given => "given",
        },
        "damping": match lin.damping { Damping::Viscous => "viscous", Damping::RigidBody => "rigid_body" },
        "friction": lin.friction.iter().map(|f| serde_json::json!({
            "joint": f.joint, "viscous": f.viscous, "coulomb": f.coulomb,
        })).collect::<Vec<_>>(),
        "locked": lin.locked.iter().map(|l| serde_json::json!({
            "joint": l.name, "position": l.position, "reason": lock_reason(&l.reason),
        })).collect::<Vec<_>>(),
        "model": lin.system,
    })
}

fn lock_reason(r: &LockReason) -> String {
    match r {
        LockReason::Given => "given".into(),
        LockReason::Default => "default (0 clamped into limits)".into(),
        LockReason::MimicOfLocked { leader } => format!("mimics locked joint {leader}"),
    }
}

fn print_report(args: &LinearizeArgs, lin: &Linearization) {
    println!("robot: {}", args.urdf.display());
    println!("state x = [q; q̇], q = [{}]", lin.coordinates.join(", "));
    for l in &lin.locked {
        println!("locked: {} = {} ({})", l.name, report::number(l.position), lock_reason(&l.reason));
    }
    match lin.tau0_source {
        Tau0Source::GravityCompensation => println!("tau0 = g(q0) (gravity compensation)"),
        Tau0Source::Given => println!("tau0 given"),
    }
    if lin.equilibrium {
        println!("operating point is an equilibrium (drift = 0)");
    } else {
        println!(
            "operating point is NOT an equilibrium: the affine term is kept, ẋ = A x + B u + drift, max |drift| = {}",
            report::number(lin.drift_norm_inf)
        );
    }
    match lin.damping {
        Damping::Viscous => println!("viscous damping from the URDF is in A"),
        Damping::RigidBody => println!("rigid-body terms only (URDF damping left out)"),
    }
    for f in lin.friction.iter().filter(|f| f.coulomb != 0.0) {
        println!(
            "note: {} has Coulomb friction {} (not linearizable; not in A)",
            f.joint,
            report::number(f.coulomb)
        );
    }
    for (label, m) in [("A", lin.system.a()), ("B", lin.system.b()), ("C", lin.system.c())] {
        println!("{label} =");
        print!("{}", report::matrix(m, 2));
    }
}

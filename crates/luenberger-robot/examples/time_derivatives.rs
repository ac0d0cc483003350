//! Times `aba_derivatives` (rigid body, like `pinocchio.computeABADerivatives`) and the full
//! `linearize` on the configurations in a JSON file, and prints the timings as JSON.
//!
//! Usage: `time_derivatives <robot.urdf> <configs.json> [--lock-fingers] [--repeat N]`, where
//! the configs file is `{"q": [[...], ...], "v": [[...], ...], "tau": [[...], ...]}`.
//! Used by tools/bench_pinocchio.py; build with `--release`.

use luenberger_robot::dynamics::derivatives::aba_derivatives;
use luenberger_robot::{linearize, load_urdf_file, Damping, LinearizeOptions, ModelOptions, Workspace};
use nalgebra::DVector;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(urdf), Some(configs)) = (args.get(1), args.get(2)) else {
        return Err(
            "usage: time_derivatives <robot.urdf> <configs.json> [--lock-fingers] [--repeat N]".into()
        );
    };
    let lock_fingers = args.iter().any(|a| a == "--lock-fingers");
    let derivatives_only = args.iter().any(|a| a == "--derivatives-only");
    let repeat: usize = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1))
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(2000);
    let mut opts = ModelOptions::default();
    if lock_fingers {
        opts.joints = Some((1..=7).map(|i| format!("panda_joint{i}")).collect());
    }
    let t_load = Instant::now();
    let model = load_urdf_file(urdf, &opts)?;
    let load_us = t_load.elapsed().as_secs_f64() * 1e6;
    let mut ws = Workspace::new(&model);
    let text = std::fs::read_to_string(configs)?;
    let json: serde_json::Value = serde_json::from_str(&text)?;
    let read = |key: &str| -> Vec<DVector<f64>> {
        json[key]
            .as_array()
            .map(|rows| {
                rows.iter()
                    .map(|r| {
                        DVector::from_vec(
                            r.as_array().map_or(vec![], |x| x.iter().filter_map(|v| v.as_f64()).collect()),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let (qs, vs, taus) = (read("q"), read("v"), read("tau"));
    let count = qs.len().min(vs.len()).min(taus.len());
    if count == 0 {
        return Err("no configurations".into());
    }
    // Warm up.
    for k in 0..count {
        aba_derivatives(&model, &mut ws, &qs[k], &vs[k], &taus[k], Damping::RigidBody)?;
    }
    let t = Instant::now();
    let mut checksum = 0.0;
    for _ in 0..repeat {
        for k in 0..count {
            aba_derivatives(&model, &mut ws, &qs[k], &vs[k], &taus[k], Damping::RigidBody)?;
            checksum += ws.dqdd_dq()[(1, 1)];
        }
    }
    let deriv_ns = t.elapsed().as_secs_f64() * 1e9 / (repeat * count) as f64;
    let lin_repeat = if derivatives_only { 0 } else { (repeat / 4).max(1) };
    let t = Instant::now();
    for _ in 0..lin_repeat {
        for k in 0..count {
            let o = LinearizeOptions {
                qd0: Some(vs[k].clone()),
                tau0: Some(taus[k].clone()),
                ..Default::default()
            };
            let lin = linearize(&model, &mut ws, &qs[k], &o)?;
            checksum += lin.system.a()[(model.dof(), 0)];
        }
    }
    let lin_ns = t.elapsed().as_secs_f64() * 1e9 / (lin_repeat * count).max(1) as f64;
    println!(
        "{{\"dof\": {}, \"configurations\": {count}, \"repeat\": {repeat}, \"aba_derivatives_ns\": {deriv_ns:.1}, \
         \"linearize_ns\": {lin_ns:.1}, \"urdf_load_us\": {load_us:.1}, \"checksum\": {checksum:e}}}",
        model.dof()
    );
    Ok(())
}

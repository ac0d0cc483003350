//! Shared helpers for the integration tests: robot paths and fixture loading.
#![allow(dead_code)]

pub mod observer_cases;

use luenberger_robot::{load_urdf_file, Model, ModelOptions};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::path::PathBuf;

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests").join("data")
}

pub fn robot_path(file: &str) -> PathBuf {
    data_dir().join("robots").join(file)
}

pub const PANDA_ARM: [&str; 7] = [
    "panda_joint1",
    "panda_joint2",
    "panda_joint3",
    "panda_joint4",
    "panda_joint5",
    "panda_joint6",
    "panda_joint7",
];

/// The three reference robots, as the fixtures model them (Panda fingers locked at 0).
pub fn reference_model(robot: &str) -> Model {
    match robot {
        "panda" => {
            let opts = ModelOptions {
                joints: Some(PANDA_ARM.iter().map(|s| s.to_string()).collect()),
                ..ModelOptions::default()
            };
            load_urdf_file(robot_path("panda.urdf"), &opts).unwrap()
        }
        "ur5" => load_urdf_file(robot_path("ur5.urdf"), &ModelOptions::default()).unwrap(),
        "double_pendulum" => {
            load_urdf_file(robot_path("double_pendulum.urdf"), &ModelOptions::default()).unwrap()
        }
        other => panic!("unknown robot {other}"),
    }
}

pub fn fixture(robot: &str) -> Value {
    let path = data_dir().join(format!("pinocchio_{robot}.json"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

pub fn vector(v: &Value) -> DVector<f64> {
    DVector::from_vec(v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
}

pub fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect();
    let (nr, nc) = (rows.len(), rows.first().map_or(0, |r| r.len()));
    DMatrix::from_fn(nr, nc, |i, j| rows[i][j])
}

/// max |ours − ref| / max |ref| (entrywise max norms), the relative error the tests bound.
pub fn rel_err(ours: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    assert_eq!(ours.shape(), reference.shape());
    let scale = reference.amax().max(f64::MIN_POSITIVE);
    (ours - reference).amax() / scale
}

pub fn rel_err_v(ours: &DVector<f64>, reference: &DVector<f64>) -> f64 {
    assert_eq!(ours.len(), reference.len());
    let scale = reference.amax().max(f64::MIN_POSITIVE);
    (ours - reference).amax() / scale
}

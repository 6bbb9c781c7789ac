//! Helpers shared by the controller tests.
#![allow(dead_code)]

use std::path::PathBuf;

use ultraspine_core::{Task, TaskName};

/// `name` with its reference replaced by the initial pose held still, and the reference
/// input by the initial rest lengths: the initial state is then an equilibrium that every
/// sensible controller must keep, with zero cost.
pub fn static_task(name: TaskName, vertebrae: usize) -> Task {
    let task = Task::new(name, vertebrae).expect("task");
    let mut x0 = task.initial_state().to_vec();
    // Zero the velocities (the paper 2D reference starts moving).
    let dof = task.params().dof_per_body();
    for b in 0..task.params().vertebrae {
        for i in 0..dof {
            x0[2 * dof * b + dof + i] = 0.0;
        }
    }
    let u0 = task.reference_inputs()[0].clone();
    task.with_start(x0.clone(), u0.clone())
        .and_then(|t| t.with_constant_reference(&x0, &u0))
        .expect("a static task")
}

/// Like [`static_task`], but the reference pose is displaced by `dx` in x (every vertebra),
/// with its inverse-statics input as the reference input.
pub fn displaced_task(name: TaskName, vertebrae: usize, dx: f64) -> Task {
    let task = static_task(name, vertebrae);
    let model = ultraspine_core::SpineModel::new(task.params().clone()).expect("model");
    let mut r = task.initial_state().to_vec();
    let dof = task.params().dof_per_body();
    for b in 0..task.params().vertebrae {
        r[2 * dof * b] += dx;
    }
    let ur = model
        .inverse_statics(&r, &ultraspine_core::StaticsOptions::default())
        .expect("statics")
        .rest_lengths;
    task.with_constant_reference(&r, &ur).expect("a displaced task")
}

/// Largest absolute difference.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The columns of a test-vector CSV (header row, numbers; `#` lines skipped).
pub fn read_csv(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/vectors")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[i]).collect()
}

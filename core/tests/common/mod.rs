//! Test-vector loading shared by the core's integration tests.
#![allow(dead_code, missing_docs)]

pub mod cases;

use std::collections::HashMap;
use std::path::PathBuf;

/// A CSV test vector: header names and rows of numbers (`NaN` kept).
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    index: HashMap<String, usize>,
}

impl Table {
    pub fn load(name: &str) -> Table {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/vectors")
            .join(name);
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let columns: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect())
            .collect();
        let index = columns.iter().enumerate().map(|(i, c)| (c.clone(), i)).collect();
        Table { columns, rows, index }
    }

    /// Raw numeric rows of a file with a comment line and no header.
    pub fn load_headerless(name: &str) -> Vec<Vec<f64>> {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/vectors")
            .join(name);
        let text = std::fs::read_to_string(&path).unwrap();
        text.lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect())
            .collect()
    }

    pub fn col(&self, name: &str) -> usize {
        *self.index.get(name).unwrap_or_else(|| panic!("no column {name}"))
    }

    pub fn get(&self, row: usize, name: &str) -> f64 {
        self.rows[row][self.col(name)]
    }

    /// Values of `names` in `row`.
    pub fn pick(&self, row: usize, names: &[String]) -> Vec<f64> {
        names.iter().map(|n| self.get(row, n)).collect()
    }
}

/// Relative difference |a − b| / max(|b|, floor).
pub fn rel(a: f64, b: f64, floor: f64) -> f64 {
    (a - b).abs() / b.abs().max(floor)
}

pub fn names(list: &[&str]) -> Vec<String> {
    list.iter().map(|s| s.to_string()).collect()
}

/// 3D state column names with a suffix, e.g. `x2_rec`.
pub fn state3d_names(suffix: &str) -> Vec<String> {
    let mut v = Vec::new();
    for k in 2..=4 {
        for s in ["x", "y", "z", "T", "G", "P", "dx", "dy", "dz", "dT", "dG", "dP"] {
            v.push(format!("{s}{k}{suffix}"));
        }
    }
    v
}

/// 3D retractions u → absolute rest lengths r0 − u.
pub fn retraction_to_rest(u: &[f64], r0: &[f64]) -> Vec<f64> {
    u.iter().zip(r0).map(|(u, r)| r - u).collect()
}

//! Random states and inputs shared by the kernel's tests: the models the kernel covers and
//! states with slack, pulling and taut-but-compressing cables.

use ultraspine_core::*;

/// A small deterministic generator (SplitMix64): the test needs reproducible numbers, not
/// statistical quality.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−a, a].
    pub fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next() - 1.0)
    }
}

/// The models the kernel must cover: 2D, 3D with n = 1, 3, 10, forward Euler, and a 3D node
/// table whose centre is off the origin (first moment ≠ 0: the coupled equations).
pub fn models() -> Vec<(String, SpineModel)> {
    let mut out = Vec::new();
    let mut add = |label: &str, p: SpineParams| out.push((label.to_owned(), SpineModel::new(p).unwrap()));
    add("spine2d", SpineParams::spine2d());
    add("spine3d n=1", SpineParams::spine3d(1));
    add("spine3d n=3", SpineParams::spine3d(3));
    add("spine3d n=10", SpineParams::spine3d(10));
    add(
        "spine2d euler",
        SpineParams {
            integrator: Integrator::Euler,
            internal_step: 1e-4,
            ..SpineParams::spine2d()
        },
    );
    let mut coupled = SpineParams::spine3d(3);
    coupled.nodes[0] = vec![0.01, -0.02, 0.03];
    add("spine3d n=3 coupled", coupled);
    let mut coupled2d = SpineParams::spine2d();
    coupled2d.nodes[0] = vec![0.02, 0.01];
    add("spine2d other nodes", coupled2d);
    out
}

/// A random state near the rest pose (angles up to 0.3 rad, fast motions) and random rest
/// lengths within ±8 % of the current cable lengths, so that slack and taut cables, and taut
/// cables shortening fast enough to have no tension, all occur.
pub fn random_case(model: &SpineModel, rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let mut x = model.rest_state();
    let d = model.dof();
    for b in 0..model.n_bodies() {
        let o = 2 * d * b;
        let n_tr = if d == 3 { 2 } else { 3 };
        for i in 0..d {
            let (pos, vel) = if i < n_tr { (0.01, 0.5) } else { (0.3, 5.0) };
            x[o + i] += rng.sym(pos);
            x[o + d + i] = rng.sym(vel);
        }
    }
    let mut lengths = vec![0.0; model.n_cables()];
    model.cable_lengths(&x, &mut lengths);
    let u = lengths.iter().map(|l| l * (1.0 + rng.sym(0.08))).collect();
    (x, u)
}

/// (slack, pulling, taut without tension) cable counts at (x, u).
pub fn cable_census(model: &SpineModel, x: &[f64], u: &[f64]) -> [usize; 3] {
    let mut lengths = vec![0.0; model.n_cables()];
    let mut tensions = vec![0.0; model.n_cables()];
    model.cable_lengths(x, &mut lengths);
    model.tensions(x, u, &mut tensions);
    let mut census = [0; 3];
    for c in 0..lengths.len() {
        let slot = if lengths[c] <= u[c] {
            0
        } else if tensions[c] > 0.0 {
            1
        } else {
            2
        };
        census[slot] += 1;
    }
    census
}

/// The map a linearisation linearises: ẋ at (x, u) (`map` None) or the state after `map`
/// internal steps with `u` held.
pub fn evaluate(model: &SpineModel, x: &[f64], u: &[f64], map: Option<usize>) -> Vec<f64> {
    let mut out = vec![0.0; model.n_states()];
    match map {
        None => model.derivative(x, u, &mut out),
        Some(n) => {
            out.copy_from_slice(x);
            model.integrate(&mut out, u, n);
        }
    }
    out
}

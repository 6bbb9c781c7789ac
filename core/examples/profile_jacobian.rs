//! Repeated discrete Jacobians (for profilers): `cargo run --release -p ultraspine-core --example profile_jacobian -- N`.
use ultraspine_core::*;
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let model = SpineModel::new(SpineParams::spine3d(3)).unwrap();
    let u = model
        .inverse_statics(&model.rest_state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths;
    let x = model.rest_state();
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        acc += model.discrete_jacobian(&x, &u, 1).a[(0, 0)];
    }
    println!(
        "{:.1} µs per 3D one-step Jacobian ({acc})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}

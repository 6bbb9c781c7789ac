//! Repeated discrete Jacobians (for profilers):
//! `cargo run --release -p ultraspine-core --example profile_jacobian -- N [STEPS] [dual]`
//! (N Jacobians of STEPS internal steps, default 200 and 1, on the 3D three-vertebra spine).
use ultraspine_core::*;
fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(200);
    let steps: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let dual = args.next().as_deref() == Some("dual");
    let model = SpineModel::new(SpineParams::spine3d(3)).unwrap();
    let u = model
        .inverse_statics(&model.rest_state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths;
    let x = model.rest_state();
    let t = std::time::Instant::now();
    let mut acc = 0.0;
    for _ in 0..n {
        let lin = if dual {
            model.discrete_jacobian_dual(&x, &u, steps)
        } else {
            model.discrete_jacobian(&x, &u, steps)
        };
        acc += lin.a[(0, 0)];
    }
    println!(
        "{:.1} µs per 3D Jacobian of {steps} steps ({acc})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}

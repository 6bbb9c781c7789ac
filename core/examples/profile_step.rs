//! Run many RK4 steps (for profilers):
//! `cargo run --release -p ultraspine-core --example profile_step -- 2d|3d N [generic|lanes]`
//! (`generic`: the generic, differentiable path instead of the specialised kernel; `lanes`:
//! four environments in the kernel's SIMD lanes, N steps each).
use ultraspine_core::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let params = if args.get(1).map(String::as_str) == Some("3d") {
        SpineParams::spine3d(3)
    } else {
        SpineParams::spine2d()
    };
    let n: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let mode = args.get(3).map(String::as_str);
    let model = SpineModel::new(params).unwrap();
    let u = model
        .inverse_statics(&model.rest_state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths;
    let mut x = model.rest_state();
    x[0] += 1e-3;
    let t = std::time::Instant::now();
    if mode == Some("generic") {
        model.integrate_generic(&mut x, &u, n);
    } else if mode == Some("lanes") {
        let mut xs = [x.clone(), x.clone(), x.clone(), x.clone()].concat();
        model.integrate_lanes(&mut xs, &[u.clone(), u.clone(), u.clone(), u.clone()].concat(), n);
        let ns = x.len();
        x.copy_from_slice(&xs[..ns]);
    } else {
        model.integrate(&mut x, &u, n);
    }
    let dt = t.elapsed().as_secs_f64();
    println!("{n} steps in {dt:.3} s: {:.0} steps/s (x0 = {})", n as f64 / dt, x[0]);
}

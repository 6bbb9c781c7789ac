//! Criterion benchmarks of the core: steps per second, discrete Jacobians, inverse statics.
//! `baseline/matmul_36x36` (a nalgebra dense product) runs in the same process so results
//! can be read as ratios on a shared, noisy machine.

use std::hint::black_box;

mod common;

use common::baseline;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ultraspine_core::*;

fn equilibrium(model: &SpineModel) -> Vec<f64> {
    model
        .inverse_statics(&model.rest_state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths
}

fn steps(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk4_step");
    g.throughput(Throughput::Elements(1000));
    for (label, params) in [
        ("spine2d_h1e-3", SpineParams::spine2d()),
        ("spine3d_n3_h1e-4", SpineParams::spine3d(3)),
        ("spine3d_n10_h1e-4", SpineParams::spine3d(10)),
        ("acc2017_legacy_h1e-3", SpineParams::acc2017()),
    ] {
        let model = SpineModel::new(params).unwrap();
        let u = equilibrium(&model);
        let mut x0 = model.rest_state();
        x0[0] += 1e-3;
        g.bench_function(format!("{label}_x1000"), |b| {
            b.iter(|| {
                let mut x = x0.clone();
                model.integrate(&mut x, black_box(&u), 1000);
                x
            })
        });
        if model.uses_kernel() {
            // The generic path the kernel replaced, in the same run (the "before" column).
            g.bench_function(format!("{label}_generic_x1000"), |b| {
                b.iter(|| {
                    let mut x = x0.clone();
                    model.integrate_generic(&mut x, black_box(&u), 1000);
                    x
                })
            });
        }
    }
    g.finish();
}

/// Four environments of one model stepped together in SIMD lanes (`integrate_lanes`), on the
/// dispatched (AVX2 where the CPU has it) and the baseline-compiled lane code: throughput is
/// per environment step, next to `rk4_step`'s scalar kernel.
fn lanes(c: &mut Criterion) {
    let mut g = c.benchmark_group("lanes");
    g.throughput(Throughput::Elements(4 * 1000));
    for (label, params) in [
        ("spine2d_h1e-3", SpineParams::spine2d()),
        ("spine3d_n3_h1e-4", SpineParams::spine3d(3)),
    ] {
        let model = SpineModel::new(params).unwrap();
        let u = equilibrium(&model);
        let (mut xs, mut us) = (Vec::new(), Vec::new());
        for e in 0..4 {
            let mut x = model.rest_state();
            x[0] += 1e-3 * (e + 1) as f64;
            xs.extend(x);
            us.extend_from_slice(&u);
        }
        for (path_label, path) in [("dispatched", LanePath::Dispatched), ("baseline", LanePath::Baseline)] {
            g.bench_function(format!("{label}_4envs_x1000_{path_label}"), |b| {
                b.iter(|| {
                    let mut x = xs.clone();
                    model.integrate_lanes_on(&mut x, black_box(&us), 1000, path);
                    x
                })
            });
        }
    }
    g.finish();
}

fn jacobians(c: &mut Criterion) {
    let mut g = c.benchmark_group("discrete_jacobian");
    for (label, params, n) in [
        ("spine2d_1step", SpineParams::spine2d(), 1),
        ("spine3d_n3_1step", SpineParams::spine3d(3), 1),
        ("spine3d_n3_control_10steps", SpineParams::spine3d(3), 10),
    ] {
        let model = SpineModel::new(params).unwrap();
        let u = equilibrium(&model);
        let x = model.rest_state();
        // The kernel's tangent-linear Jacobians, and the dual numbers they replaced (same run).
        g.bench_function(label, |b| b.iter(|| model.discrete_jacobian(black_box(&x), &u, n)));
        g.bench_function(format!("{label}_dual"), |b| {
            b.iter(|| model.discrete_jacobian_dual(black_box(&x), &u, n))
        });
    }
    g.finish();
}

fn statics(c: &mut Criterion) {
    let mut g = c.benchmark_group("inverse_statics");
    for (label, params) in [
        ("spine2d", SpineParams::spine2d()),
        ("spine3d_n3", SpineParams::spine3d(3)),
    ] {
        let model = SpineModel::new(params).unwrap();
        let x = model.rest_state();
        g.bench_function(label, |b| {
            b.iter(|| model.inverse_statics(black_box(&x), &StaticsOptions::default()))
        });
    }
    g.finish();
}

criterion_group!(benches, baseline, steps, lanes, jacobians, statics);
criterion_main!(benches);

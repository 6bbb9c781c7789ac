//! What both benchmarks run: the baseline every figure is read against.

use std::hint::black_box;

use criterion::Criterion;
use nalgebra::DMatrix;

/// `baseline/matmul_36x36`: a nalgebra dense product of two 36 × 36 matrices, run in the same
/// process as the benchmarks so that their results can be read as ratios on a shared, noisy
/// machine (the README reports them so).
pub fn baseline(c: &mut Criterion) {
    let a = DMatrix::<f64>::from_fn(36, 36, |i, j| ((i * 7 + j) % 13) as f64 * 0.1);
    let b = DMatrix::<f64>::from_fn(36, 36, |i, j| ((i + 3 * j) % 11) as f64 * 0.1);
    c.bench_function("baseline/matmul_36x36", |bch| {
        bch.iter(|| black_box(&a) * black_box(&b))
    });
}

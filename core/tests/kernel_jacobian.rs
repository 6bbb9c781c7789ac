//! The kernel's exact Jacobians (tangent-linear code chained through the stages) against the
//! dual-number Jacobians of the generic code and against central differences, at random
//! states with slack, pulling and taut-but-compressing cables. Run with `--nocapture` to see
//! the measured agreement.
//!
//! Tolerance against the dual numbers: `max |ΔA| ≤ 1e-12 · max |A|` (and the same for B), the
//! entries' error relative to the matrix's largest entry: both are exact, so they differ by
//! rounding only, but entries far below the largest carry its absolute rounding error.

mod common;

use common::cases::{Rng, cable_census, evaluate, models, random_case};
use nalgebra::DMatrix;
use ultraspine_core::*;

/// `max |a − b| / max |b|` over the matrix (0 if both are zero).
fn matrix_gap(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax();
    let gap = (a - b).amax();
    if scale == 0.0 { gap } else { gap / scale }
}

/// The kernel's models and a 3D forward-Euler one.
fn jacobian_models() -> Vec<(String, SpineModel)> {
    let mut out = models();
    let euler3d = SpineParams {
        integrator: Integrator::Euler,
        ..SpineParams::spine3d(3)
    };
    out.push(("spine3d n=3 euler".to_owned(), SpineModel::new(euler3d).unwrap()));
    out
}

/// Which map a Jacobian linearises: ẋ (None) or n internal steps.
fn linearize(model: &SpineModel, x: &[f64], u: &[f64], map: Option<usize>, dual: bool) -> Linearization {
    match (map, dual) {
        (None, false) => model.continuous_jacobian(x, u),
        (None, true) => model.continuous_jacobian_dual(x, u),
        (Some(n), false) => model.discrete_jacobian(x, u, n),
        (Some(n), true) => model.discrete_jacobian_dual(x, u, n),
    }
}

#[test]
fn the_kernels_jacobians_equal_the_dual_numbers_to_1e_12_at_random_states() {
    let mut rng = Rng(23);
    for (label, model) in jacobian_models() {
        let cases = if model.n_bodies() > 3 { 3 } else { 12 };
        let mut census = [0; 3];
        let mut worst = [0.0f64; 3];
        for _ in 0..cases {
            let (x, u) = random_case(&model, &mut rng);
            let c = cable_census(&model, &x, &u);
            for i in 0..3 {
                census[i] += c[i];
            }
            for (slot, map) in [None, Some(1), Some(10)].into_iter().enumerate() {
                let fast = linearize(&model, &x, &u, map, false);
                let dual = linearize(&model, &x, &u, map, true);
                assert_eq!(fast.value, dual.value, "{label} {map:?}: the value is the kernel's");
                assert_eq!(fast.value, evaluate(&model, &x, &u, map), "{label} {map:?}");
                let gap = matrix_gap(&fast.a, &dual.a).max(matrix_gap(&fast.b, &dual.b));
                worst[slot] = worst[slot].max(gap);
                assert!(gap <= 1e-12, "{label} {map:?}: Jacobians differ by {gap:e}");
            }
        }
        eprintln!(
            "{label}: continuous {:.1e}, 1 step {:.1e}, 10 steps {:.1e} relative to the largest entry; cables slack / \
             pulling / taut without tension: {census:?}",
            worst[0], worst[1], worst[2]
        );
        assert!(
            census.iter().all(|&n| n > 0),
            "{label}: every cable regime must occur {census:?}"
        );
    }
}

/// Central differences, except across a kink: where a perturbation of one column flips a
/// cable between slack and pulling at some stage, the forward and backward differences
/// disagree, and the exact Jacobian (the derivative of the branch the plant takes) must match
/// the one-sided difference on the unperturbed state's side, to first order.
#[test]
fn the_kernels_jacobians_match_central_differences_to_1e_6_away_from_kinks() {
    let mut rng = Rng(31);
    for (label, model) in jacobian_models() {
        let (ns, nu) = (model.n_states(), model.n_cables());
        let (mut worst, mut worst_kink) = (0.0f64, 0.0f64);
        let (mut columns, mut kinks) = (0, 0);
        for _ in 0..2 {
            let (x, u) = random_case(&model, &mut rng);
            for map in [None, Some(1), Some(10)] {
                let lin = linearize(&model, &x, &u, map, false);
                let f0 = evaluate(&model, &x, &u, map);
                for j in 0..ns + nu {
                    let (mut xp, mut xm, mut up, mut um) = (x.clone(), x.clone(), u.clone(), u.clone());
                    let eps = 1e-6 * if j < ns { 1.0f64.max(x[j].abs()) } else { u[j - ns] };
                    if j < ns {
                        xp[j] += eps;
                        xm[j] -= eps;
                    } else {
                        up[j - ns] += eps;
                        um[j - ns] -= eps;
                    }
                    let (fp, fm) = (evaluate(&model, &xp, &up, map), evaluate(&model, &xm, &um, map));
                    let (exact, scale): (Vec<f64>, f64) = if j < ns {
                        (lin.a.column(j).iter().copied().collect(), lin.a.amax())
                    } else {
                        (lin.b.column(j - ns).iter().copied().collect(), lin.b.amax())
                    };
                    let forward: Vec<f64> = (0..ns).map(|i| (fp[i] - f0[i]) / eps).collect();
                    let backward: Vec<f64> = (0..ns).map(|i| (f0[i] - fm[i]) / eps).collect();
                    let gap = |a: &[f64]| (0..ns).fold(0.0f64, |m, i| m.max((a[i] - exact[i]).abs())) / scale;
                    let sides = (0..ns).fold(0.0f64, |m, i| m.max((forward[i] - backward[i]).abs())) / scale;
                    columns += 1;
                    if sides > 1e-4 {
                        kinks += 1;
                        let one_sided = gap(&forward).min(gap(&backward));
                        worst_kink = worst_kink.max(one_sided);
                        assert!(
                            one_sided <= 1e-4,
                            "{label} {map:?}, column {j} at a kink: {one_sided:e}"
                        );
                        continue;
                    }
                    let central: Vec<f64> = (0..ns).map(|i| (fp[i] - fm[i]) / (2.0 * eps)).collect();
                    let g = gap(&central);
                    worst = worst.max(g);
                    assert!(g <= 1e-6, "{label} {map:?}, column {j}: {g:e} from central differences");
                }
            }
        }
        eprintln!(
            "{label}: central differences within {worst:.1e} of the largest entry; {kinks} of {columns} columns at a \
             kink, one-sided within {worst_kink:.1e}"
        );
        assert!(kinks * 10 <= columns, "{label}: {kinks} of {columns} columns at a kink");
    }
}

#[test]
fn the_dual_number_path_stays_for_models_without_a_kernel() {
    for params in [SpineParams::tcst2018(), SpineParams::acc2017()] {
        let model = SpineModel::new(params).unwrap();
        assert!(!model.uses_kernel());
        let x = model.rest_state();
        let u = model
            .inverse_statics(&x, &StaticsOptions::default())
            .map(|s| s.rest_lengths)
            .unwrap_or_else(|_| vec![0.1; model.n_cables()]);
        assert_eq!(
            model.discrete_jacobian(&x, &u, 2),
            model.discrete_jacobian_dual(&x, &u, 2)
        );
        assert_eq!(
            model.continuous_jacobian(&x, &u),
            model.continuous_jacobian_dual(&x, &u)
        );
    }
}

/// What an FMU importer does with the FMU's directional derivatives (`fmu/examples/
/// mpc_through_fmu.py`): push every tangent column through the integrator's stages with
/// [`DerivativeTangent::apply`], combining the stages in the discrete Jacobian's order. It must
/// give `discrete_jacobian`'s value, A and B bit for bit (`==`, which does not tell -0 from +0).
fn tangents_through_the_stages(model: &SpineModel, x: &[f64], u: &[f64], n_steps: usize) -> Linearization {
    let (ns, nu) = (model.n_states(), model.n_cables());
    let p = model.params();
    let h = p.internal_step;
    let rk4 = matches!(p.integrator, Integrator::Rk4);
    let mut xv = x.to_vec();
    // Column c of the tangent: its state part (∂x/∂(x0, u) column c) and its input seed.
    let cols = ns + nu;
    let mut t: Vec<Vec<f64>> = (0..cols)
        .map(|c| (0..ns).map(|i| f64::from(u8::from(i == c))).collect())
        .collect();
    let seed_u = |c: usize| -> Vec<f64> { (0..nu).map(|j| f64::from(u8::from(ns + j == c))).collect() };
    let stage_k = |at: &[f64], t: &[Vec<f64>]| -> (Vec<f64>, Vec<Vec<f64>>) {
        let tangent = model.derivative_tangent(at, u).expect("a kernel model");
        let k = (0..cols)
            .map(|c| {
                let mut out = vec![0.0; ns];
                tangent.apply(&t[c], &seed_u(c), &mut out);
                out
            })
            .collect();
        (tangent.value().to_vec(), k)
    };
    let plus = |a: &[f64], b: &[f64], c: f64| -> Vec<f64> { a.iter().zip(b).map(|(&a, &b)| a + b * c).collect() };
    for _ in 0..n_steps {
        if !rk4 {
            let (k1, d1) = stage_k(&xv, &t);
            xv = plus(&xv, &k1, h);
            t = t.iter().zip(&d1).map(|(t, d)| plus(t, d, h)).collect();
            continue;
        }
        let (half, sixth) = (0.5 * h, h / 6.0);
        let (k1, d1) = stage_k(&xv, &t);
        let s1: Vec<Vec<f64>> = t.iter().zip(&d1).map(|(t, d)| plus(t, d, half)).collect();
        let (k2, d2) = stage_k(&plus(&xv, &k1, half), &s1);
        let s2: Vec<Vec<f64>> = t.iter().zip(&d2).map(|(t, d)| plus(t, d, half)).collect();
        let (k3, d3) = stage_k(&plus(&xv, &k2, half), &s2);
        let s3: Vec<Vec<f64>> = t.iter().zip(&d3).map(|(t, d)| plus(t, d, h)).collect();
        let (k4, d4) = stage_k(&plus(&xv, &k3, h), &s3);
        for c in 0..cols {
            for i in 0..ns {
                let sum = d1[c][i] + d2[c][i] * 2.0;
                let sum = sum + d3[c][i] * 2.0;
                t[c][i] += (sum + d4[c][i]) * sixth;
            }
        }
        for i in 0..ns {
            xv[i] += (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth;
        }
    }
    Linearization {
        value: xv,
        a: DMatrix::from_fn(ns, ns, |i, j| t[j][i]),
        b: DMatrix::from_fn(ns, nu, |i, j| t[ns + j][i]),
    }
}

#[test]
fn directional_derivatives_pushed_through_the_stages_give_the_discrete_jacobian_bit_for_bit() {
    let mut rng = Rng(41);
    for (label, model) in jacobian_models() {
        let cases = if model.n_bodies() > 3 { 2 } else { 6 };
        let mut census = [0; 3];
        for _ in 0..cases {
            let (x, u) = random_case(&model, &mut rng);
            let c = cable_census(&model, &x, &u);
            for i in 0..3 {
                census[i] += c[i];
            }
            for n in [1, 3] {
                let want = model.discrete_jacobian(&x, &u, n);
                let got = tangents_through_the_stages(&model, &x, &u, n);
                assert_eq!(got.value, want.value, "{label}, {n} steps: the value");
                assert!(
                    got.a == want.a,
                    "{label}, {n} steps: A differs by {:e}",
                    (&got.a - &want.a).amax()
                );
                assert!(
                    got.b == want.b,
                    "{label}, {n} steps: B differs by {:e}",
                    (&got.b - &want.b).amax()
                );
            }
        }
        assert!(
            census[0] > 0 && census[1] > 0,
            "{label}: slack and pulling cables {census:?}"
        );
    }
}

#[test]
fn a_derivative_tangent_is_the_continuous_jacobian_along_any_direction() {
    let mut rng = Rng(43);
    for (label, model) in jacobian_models() {
        let (ns, nu) = (model.n_states(), model.n_cables());
        let (x, u) = random_case(&model, &mut rng);
        let tangent = model.derivative_tangent(&x, &u).expect("a kernel model");
        assert!(tangent.is_at(&x, &u) && !tangent.is_at(&u, &x));
        assert_eq!(
            tangent.value(),
            &evaluate(&model, &x, &u, None)[..],
            "{label}: the value is the kernel's ẋ"
        );
        let jac = model.continuous_jacobian(&x, &u);
        for _ in 0..4 {
            let dx: Vec<f64> = (0..ns).map(|_| rng.sym(1.0)).collect();
            let du: Vec<f64> = (0..nu).map(|_| rng.sym(1.0)).collect();
            let mut got = vec![0.0; ns];
            tangent.apply(&dx, &du, &mut got);
            let want =
                &jac.a * DMatrix::from_column_slice(ns, 1, &dx) + &jac.b * DMatrix::from_column_slice(nu, 1, &du);
            let dual = model.directional_derivatives(
                &x,
                &u,
                &dx,
                &du,
                TangentOutputs {
                    derivative: true,
                    ..Default::default()
                },
            );
            let scale = want.amax().max(1.0);
            for i in 0..ns {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-12 * scale,
                    "{label} row {i}: {} vs {}",
                    got[i],
                    want[i]
                );
                assert!(
                    (got[i] - dual.derivative[i]).abs() <= 1e-12 * scale,
                    "{label} row {i}: {} vs the dual numbers' {}",
                    got[i],
                    dual.derivative[i]
                );
            }
        }
    }
    // No kernel, no tangent: the dual numbers serve those models.
    let legacy = SpineModel::new(SpineParams::acc2017()).unwrap();
    assert!(
        legacy
            .derivative_tangent(&legacy.rest_state(), &vec![0.1; legacy.n_cables()])
            .is_none()
    );
}

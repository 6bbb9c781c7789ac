//! The core's Jacobian-vector product (what the FMUs' directional derivatives return) against
//! the full continuous Jacobians and against central differences.

use ultraspine_core::{SpineModel, SpineParams, TangentOutputs};

fn check(params: SpineParams) {
    let model = SpineModel::new(params).unwrap();
    let (ns, nc) = (model.n_states(), model.n_cables());
    let mut x = model.rest_state();
    // A moving, slightly displaced pose, with every cable taut.
    for (i, v) in x.iter_mut().enumerate() {
        *v += 1e-3 * ultraspine_core::math::sin((i as f64) * 0.7);
    }
    let u: Vec<f64> = model.params().nominal_rest_lengths().iter().map(|r| 0.95 * r).collect();
    let dx: Vec<f64> = (0..ns).map(|i| ultraspine_core::math::cos((i as f64) * 1.3)).collect();
    let du: Vec<f64> = (0..nc).map(|j| ultraspine_core::math::sin((j as f64) * 0.4)).collect();
    let all = TangentOutputs {
        tensions: true,
        cable_lengths: true,
        derivative: true,
    };
    let t = model.directional_derivatives(&x, &u, &dx, &du, all);
    // ẋ's tangent is A dx + B du of the continuous Jacobians.
    let lin = model.continuous_jacobian(&x, &u);
    let want = &lin.a * nalgebra::DVector::from_column_slice(&dx) + &lin.b * nalgebra::DVector::from_column_slice(&du);
    for i in 0..ns {
        assert!(
            (t.derivative[i] - want[i]).abs() <= 1e-12 * (1.0 + want[i].abs()),
            "ẋ[{i}]"
        );
    }
    // Tensions and lengths against central differences.
    let h = 1e-6;
    let at = |s: f64| {
        let xs: Vec<f64> = x.iter().zip(&dx).map(|(a, d)| a + s * d).collect();
        let us: Vec<f64> = u.iter().zip(&du).map(|(a, d)| a + s * d).collect();
        let (mut tt, mut ll) = (vec![0.0; nc], vec![0.0; nc]);
        model.tensions(&xs, &us, &mut tt);
        model.cable_lengths(&xs, &mut ll);
        (tt, ll)
    };
    let ((tp, lp), (tm, lm)) = (at(h), at(-h));
    for j in 0..nc {
        let (ft, fl) = ((tp[j] - tm[j]) / (2.0 * h), (lp[j] - lm[j]) / (2.0 * h));
        assert!(
            (t.tensions[j] - ft).abs() <= 1e-5 * (1.0 + ft.abs()),
            "tension {j}: {} vs {ft}",
            t.tensions[j]
        );
        assert!((t.cable_lengths[j] - fl).abs() <= 1e-6 * (1.0 + fl.abs()), "length {j}");
    }
    // What was not asked for is not computed.
    let only = model.directional_derivatives(
        &x,
        &u,
        &dx,
        &du,
        TangentOutputs {
            derivative: true,
            ..TangentOutputs::default()
        },
    );
    assert!(only.tensions.is_empty() && only.cable_lengths.is_empty() && only.derivative == t.derivative);
}

#[test]
fn directional_derivatives_equal_the_jacobians_2d() {
    check(SpineParams::spine2d());
}

#[test]
fn directional_derivatives_equal_the_jacobians_3d() {
    check(SpineParams::spine3d(3));
}

//! Every error path of the core: each is a typed error, and the model is left as it was.

use ultraspine_core::*;

fn equilibrium(spine: &Spine) -> Vec<f64> {
    spine
        .model()
        .inverse_statics(spine.state(), &StaticsOptions::default())
        .unwrap()
        .rest_lengths
}

#[test]
fn bad_rest_lengths_are_refused_and_change_nothing() {
    let mut spine = Spine::new(SpineParams::spine2d()).unwrap();
    let u = equilibrium(&spine);
    spine.step(&u).unwrap();
    let (before, t) = (spine.state().to_vec(), spine.time());
    for (bad, index) in [(f64::NAN, 2), (f64::INFINITY, 0), (f64::NEG_INFINITY, 3)] {
        let mut v = u.clone();
        v[index] = bad;
        let e = spine.step(&v).unwrap_err();
        assert!(
            matches!(e, SpineError::NonFiniteRestLength { index: i, .. } if i == index),
            "{e}"
        );
    }
    let mut v = u.clone();
    v[1] = 0.0;
    assert!(matches!(
        spine.step(&v).unwrap_err(),
        SpineError::NonPositiveRestLength { index: 1, .. }
    ));
    v[1] = -0.05;
    let e = spine.step(&v).unwrap_err();
    assert!(
        e.to_string().contains("rest length 1") && e.to_string().contains("-0.05"),
        "{e}"
    );
    assert!(matches!(
        spine.step(&u[..3]).unwrap_err(),
        SpineError::Dimension {
            expected: 4,
            got: 3,
            ..
        }
    ));
    assert_eq!(spine.state(), &before[..]);
    assert_eq!(spine.time(), t);
}

#[test]
fn legacy_variants_accept_any_finite_rest_length() {
    // The published 3D run drives rest lengths down to −0.099 m.
    let mut spine = Spine::new(SpineParams::acc2017()).unwrap();
    let mut u = spine.params().nominal_rest_lengths();
    u[0] = -0.099;
    spine.step(&u).unwrap();
    let mut spine = Spine::new(SpineParams::tcst2018()).unwrap();
    spine.step(&[0.0, -0.01, 0.13, 0.13]).unwrap();
    assert!(spine.step(&[f64::NAN, 0.1, 0.13, 0.13]).is_err());
}

#[test]
fn bad_states_are_refused() {
    let mut spine = Spine::new(SpineParams::spine3d(3)).unwrap();
    let good = spine.state().to_vec();
    let mut x = good.clone();
    x[7] = f64::NAN;
    assert!(matches!(
        spine.set_state(&x).unwrap_err(),
        SpineError::NonFiniteState { index: 7, .. }
    ));
    let mut x = good.clone();
    x[12 + 4] = std::f64::consts::FRAC_PI_2 - 1e-4;
    let e = spine.set_state(&x).unwrap_err();
    assert!(matches!(e, SpineError::EulerSingularity { vertebra: 2, .. }), "{e}");
    let mut x = good.clone();
    x[4] = -std::f64::consts::FRAC_PI_2;
    assert!(matches!(
        spine.set_state(&x).unwrap_err(),
        SpineError::EulerSingularity { vertebra: 1, .. }
    ));
    assert!(matches!(
        spine.set_state(&good[..35]).unwrap_err(),
        SpineError::Dimension { .. }
    ));
    assert_eq!(spine.state(), &good[..]);
}

#[test]
fn a_diverging_step_is_an_error_and_leaves_the_state() {
    // An absurd (but finite) stiffness overflows the forces within a few steps.
    let params = SpineParams {
        integrator: Integrator::Euler,
        internal_step: 0.01,
        stiffness: 1e300,
        ..SpineParams::spine2d()
    };
    let mut spine = Spine::new(params).unwrap();
    let u = [0.05, 0.05, 0.05, 0.05];
    let mut failed = None;
    for _ in 0..2000 {
        let before = spine.state().to_vec();
        let t = spine.time();
        if let Err(e) = spine.step(&u) {
            assert_eq!(spine.state(), &before[..]);
            assert_eq!(spine.time(), t);
            failed = Some(e);
            break;
        }
    }
    let e = failed.expect("the run should diverge");
    let SpineError::Diverged { cause, reason, .. } = &e else {
        panic!("expected Diverged, got {e}");
    };
    assert!(matches!(cause, DivergenceCause::NonFinite { .. }), "{e}");
    assert_eq!(reason, &cause.to_string());
    assert!(e.to_string().contains(&cause.to_string()), "{e}");
}

#[test]
fn a_step_onto_the_euler_singularity_diverges_with_that_cause() {
    // Forward Euler moves G by h·Ġ in one step: from 1 rad onto π/2, every entry finite.
    let params = SpineParams {
        integrator: Integrator::Euler,
        ..SpineParams::spine3d(3)
    };
    let h = params.internal_step;
    let mut spine = Spine::new(params).unwrap();
    let layout = spine.model().layout();
    let mut x = spine.state().to_vec();
    x[layout.bend_angle(1)] = 1.0;
    x[layout.bend_angle_rate(1)] = (std::f64::consts::FRAC_PI_2 - 1.0) / h;
    spine.set_state(&x).unwrap();
    let u = spine.params().nominal_rest_lengths();
    let e = spine.step(&u).unwrap_err();
    assert_eq!(spine.state(), &x[..]);
    let SpineError::Diverged { cause, reason, .. } = &e else {
        panic!("expected Diverged, got {e}");
    };
    assert!(
        matches!(cause, DivergenceCause::EulerSingularity { vertebra: 2, .. }),
        "{e}"
    );
    assert_eq!(reason, &cause.to_string());
    // The message is that of the state error of the same kind.
    assert_eq!(cause.to_string(), SpineError::from(cause.clone()).to_string());
    assert!(e.to_string().contains("singularity"), "{e}");
}

#[test]
fn invalid_parameters_name_the_field() {
    let cases: Vec<(SpineParams, &str)> = vec![
        (
            SpineParams {
                vertebrae: 0,
                ..SpineParams::spine3d(3)
            },
            "vertebrae",
        ),
        (SpineParams::spine3d(11), "vertebrae"),
        (
            SpineParams {
                vertebrae: 2,
                ..SpineParams::spine2d()
            },
            "vertebrae",
        ),
        (
            SpineParams {
                node_mass: -1.0,
                ..SpineParams::spine2d()
            },
            "node_mass",
        ),
        (
            SpineParams {
                internal_step: 0.0,
                ..SpineParams::spine2d()
            },
            "internal_step",
        ),
        (
            SpineParams {
                damping: f64::NAN,
                ..SpineParams::spine2d()
            },
            "damping",
        ),
        (
            SpineParams {
                stiffness: -5.0,
                ..SpineParams::spine2d()
            },
            "stiffness",
        ),
        (
            SpineParams {
                gravity: f64::INFINITY,
                ..SpineParams::spine2d()
            },
            "gravity",
        ),
        (
            SpineParams {
                control_substeps: 0,
                ..SpineParams::spine2d()
            },
            "control_substeps",
        ),
        (
            SpineParams {
                variant: Variant::Acc2017,
                ..SpineParams::spine2d()
            },
            "variant",
        ),
        (
            SpineParams {
                variant: Variant::Tcst2018,
                ..SpineParams::spine3d(3)
            },
            "variant",
        ),
    ];
    for (p, field) in cases {
        match p.validate().unwrap_err() {
            SpineError::InvalidParameter { field: f, .. } => assert_eq!(f, field),
            e => panic!("{field}: {e}"),
        }
        assert!(Spine::new(p).is_err());
    }
    let mut p = SpineParams::spine3d(2);
    p.cables[9].upper.node = 7;
    assert!(p.validate().unwrap_err().to_string().contains("cables[9].upper.node"));
    let mut p = SpineParams::spine3d(2);
    p.cables[3].lower.body = 2;
    assert!(p.validate().unwrap_err().to_string().contains("cables[3]"));
    let mut p = SpineParams::spine2d();
    p.nodes[2] = vec![0.1, 0.2, 0.3];
    assert!(p.validate().unwrap_err().to_string().contains("nodes[2]"));
}

#[test]
fn model_files_round_trip_and_malformed_files_name_the_field() {
    for p in [SpineParams::spine2d(), SpineParams::acc2017(), SpineParams::spine3d(5)] {
        assert_eq!(SpineParams::from_toml_str(&p.to_toml_string()).unwrap(), p);
        assert_eq!(SpineParams::from_json_str(&p.to_json_string()).unwrap(), p);
    }
    let text = SpineParams::spine2d()
        .to_toml_string()
        .replace("stiffness = 2000.0", "stiffness = \"stiff\"");
    let e = SpineParams::from_toml_str(&text).unwrap_err();
    assert!(
        matches!(e, SpineError::Config { format: "TOML", .. }) && e.to_string().contains("stiffness"),
        "{e}"
    );
    let text = SpineParams::spine2d()
        .to_toml_string()
        .replace("damping = 50.0", "dampnig = 50.0");
    let e = SpineParams::from_toml_str(&text).unwrap_err();
    assert!(e.to_string().contains("dampnig"), "{e}");
    let text = SpineParams::spine2d()
        .to_json_string()
        .replace("\"internal_step\": 0.001", "\"internal_step\": -1.0");
    let e = SpineParams::from_json_str(&text).unwrap_err();
    assert!(
        matches!(&e, SpineError::InvalidParameter { field, .. } if field == "internal_step"),
        "{e}"
    );
    let e = SpineParams::from_json_str("{\"model\": \"spine4d\"}").unwrap_err();
    assert!(e.to_string().contains("spine4d"), "{e}");
}

#[test]
fn unknown_task_name_lists_the_known_ones() {
    let e = "bend4d".parse::<TaskName>().unwrap_err();
    assert!(e.to_string().contains("bend2d-paper"), "{e}");
    for t in TaskName::ALL {
        assert_eq!(t.as_str().parse::<TaskName>().unwrap(), t);
    }
    assert!(Task::new(TaskName::Bend3dLegacy, 4).is_err());
}

#[test]
fn tasks_start_in_equilibrium_with_their_reference_input() {
    for name in TaskName::ALL {
        let task = Task::new(name, 3).unwrap();
        assert!(
            (task.control_period() - task.reference().dt).abs() < 1e-15,
            "{name}: control period"
        );
        if matches!(
            name,
            TaskName::Bend2dPaper | TaskName::Bend2dLegacy | TaskName::Bend3dLegacy
        ) {
            // These start with the paper's reference velocities or the legacy law.
            continue;
        }
        let model = SpineModel::new(task.params().clone()).unwrap();
        let mut xd = vec![0.0; model.n_states()];
        model.derivative(task.initial_state(), task.initial_rest_lengths(), &mut xd);
        assert!(xd.iter().all(|a| a.abs() < 1e-9), "{name}: {xd:?}");
        assert_eq!(task.reference_inputs().len(), task.reference().len());
        assert!(
            (task.control_period() - task.reference().dt).abs() < 1e-15,
            "{name}: control period"
        );
    }
}

#[test]
fn tasks_on_other_parameters_are_in_equilibrium_with_their_own_reference_input() {
    let base = Task::new(TaskName::Bend3d, 3).unwrap();
    let params = SpineParams {
        stiffness: 2.0 * base.params().stiffness,
        node_mass: 1.5 * base.params().node_mass,
        ..base.params().clone()
    };
    let task = Task::with_params(TaskName::Bend3d, params).unwrap();
    assert_eq!(task.reference().states, base.reference().states);
    assert_ne!(task.reference_inputs(), base.reference_inputs());
    let model = SpineModel::new(task.params().clone()).unwrap();
    let mut xd = vec![0.0; model.n_states()];
    model.derivative(task.initial_state(), task.initial_rest_lengths(), &mut xd);
    assert!(xd.iter().all(|a| a.abs() < 1e-9), "{xd:?}");

    let e = Task::with_params(TaskName::Bend2d, base.params().clone()).unwrap_err();
    assert!(e.to_string().contains("model"), "{e}");
    let e = Task::with_params(
        TaskName::Bend3d,
        SpineParams {
            internal_step: 3e-4,
            ..base.params().clone()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("internal_step"), "{e}");
    let e = Task::with_params(
        TaskName::Bend3d,
        SpineParams {
            stiffness: -1.0,
            ..base.params().clone()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("stiffness"), "{e}");
}

#[test]
fn a_task_changes_only_through_methods_that_check_what_they_are_given() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let (n, m) = (task.params().n_states(), task.params().n_cables());
    // The noise switch: only the plant's flag changes, not what derives from the model.
    let noisy = task.clone().with_noise(true);
    assert!(noisy.params().noise.enabled && !task.params().noise.enabled);
    assert_eq!(noisy.reference_inputs(), task.reference_inputs());
    assert_eq!(noisy.initial_state(), task.initial_state());
    assert!(!noisy.with_noise(false).params().noise.enabled);

    // Another start: checked as the plant checks a state and an input.
    let x = task.initial_state().to_vec();
    let u = task.initial_rest_lengths().to_vec();
    let moved = task.clone().with_start(x.clone(), u.clone()).unwrap();
    assert_eq!(moved.initial_state(), x.as_slice());
    let err = task.clone().with_start(x[..n - 1].to_vec(), u.clone()).unwrap_err();
    assert!(matches!(err, SpineError::Dimension { .. }), "{err}");
    let mut nan = x.clone();
    nan[1] = f64::NAN;
    let err = task.clone().with_start(nan, u.clone()).unwrap_err();
    assert!(matches!(err, SpineError::NonFiniteState { .. }), "{err}");
    let mut negative = u.clone();
    negative[m - 1] = -0.1;
    let err = task.clone().with_start(x.clone(), negative.clone()).unwrap_err();
    assert!(matches!(err, SpineError::NonPositiveRestLength { .. }), "{err}");

    // A constant reference: every sample and every reference input, the length unchanged.
    let held = task.clone().with_constant_reference(&x, &u).unwrap();
    assert_eq!(held.reference().len(), task.reference().len());
    assert_eq!(held.steps(), task.steps());
    assert!(held.reference().states.iter().all(|s| s == &x));
    assert!(held.reference_inputs().iter().all(|r| r == &u));
    let err = task.clone().with_constant_reference(&x, &negative).unwrap_err();
    assert!(matches!(err, SpineError::NonPositiveRestLength { .. }), "{err}");
}

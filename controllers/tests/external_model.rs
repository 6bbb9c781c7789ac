//! `ReferenceMpc::act_with_model`: the prediction model given from outside goes through the
//! same QP code as `act`'s own linearisation (bit-identical actions for the same model), is
//! really used, and a malformed model is a typed error that leaves the policy unchanged.

use ultraspine_controllers::{AffineModel, ControlError, Observation, Policy, ReferenceMpc, ReferenceMpcConfig};
use ultraspine_core::{Linearization, Spine, SpineModel, Task, TaskName};

fn mpc(task: &Task) -> ReferenceMpc {
    ReferenceMpc::new(task, ReferenceMpcConfig::default()).unwrap()
}

/// The model `act` builds: the core's discrete Jacobian over one control period at
/// (x_t, linearization_input).
fn native_model(task: &Task, policy: &ReferenceMpc, obs: &Observation<'_>) -> AffineModel {
    let model = SpineModel::new(task.params().clone()).unwrap();
    let u = policy.linearization_input(obs).to_vec();
    let lin = model.discrete_jacobian(obs.state, &u, task.params().control_substeps as usize);
    AffineModel::from_linearization(lin, obs.state, &u).unwrap()
}

/// Closed loops of `act` and of `act_with_model(native model)` side by side: every action and
/// so every state must be bit-identical.
fn same_closed_loop(name: TaskName, vertebrae: usize, steps: usize) {
    let task = Task::new(name, vertebrae).unwrap();
    let (mut native, mut external) = (mpc(&task), mpc(&task));
    native.reset(0);
    external.reset(0);
    let mut a = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    let mut b = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    for step in 0..steps {
        let obs_a = Observation {
            state: a.state(),
            step,
            task: &task,
        };
        let obs_b = Observation {
            state: b.state(),
            step,
            task: &task,
        };
        if step > 0 {
            assert_eq!(native.linearization_input(&obs_a), external.linearization_input(&obs_b));
        }
        let m = native_model(&task, &external, &obs_b);
        let ua = native.act(&obs_a).unwrap();
        let ub = external.act_with_model(&obs_b, &m).unwrap();
        assert_eq!(ua.rest_lengths, ub.rest_lengths, "{name:?} step {step}");
        assert_eq!(ua.diagnostics.status, ub.diagnostics.status);
        assert_eq!(ua.diagnostics.iterations, ub.diagnostics.iterations);
        assert_eq!(native.last_solution(), external.last_solution());
        // The policy remembers what it returned: the next linearisation input.
        let next = Observation {
            state: b.state(),
            step: step + 1,
            task: &task,
        };
        assert_eq!(external.linearization_input(&next), &ub.rest_lengths[..]);
        a.control_step(&ua.rest_lengths).unwrap();
        b.control_step(&ub.rest_lengths).unwrap();
        assert_eq!(a.state(), b.state());
    }
}

#[test]
fn native_model_through_act_with_model_is_bit_identical_to_act_bend2d() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    same_closed_loop(TaskName::Bend2d, 1, task.steps());
}

#[test]
fn native_model_through_act_with_model_is_bit_identical_to_act_bend3d() {
    same_closed_loop(TaskName::Bend3d, 3, 4);
}

#[test]
fn linearization_input_at_step_zero_is_the_tasks_initial_input() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let mut p = mpc(&task);
    let obs = Observation {
        state: task.initial_state(),
        step: 0,
        task: &task,
    };
    assert_eq!(p.linearization_input(&obs), task.initial_rest_lengths());
    let u = p.act(&obs).unwrap().rest_lengths;
    // A new episode (step 0 again) linearises at the initial input, not at the last action.
    assert_eq!(p.linearization_input(&obs), task.initial_rest_lengths());
    let obs1 = Observation { step: 1, ..obs };
    assert_eq!(p.linearization_input(&obs1), &u[..]);
}

#[test]
fn the_given_model_is_the_one_used() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let mut p = mpc(&task);
    let obs = Observation {
        state: task.initial_state(),
        step: 0,
        task: &task,
    };
    let m = native_model(&task, &p, &obs);
    let exact = p.act_with_model(&obs, &m).unwrap().rest_lengths;
    let mut weak = m.clone();
    weak.b *= 0.5;
    let other = p.act_with_model(&obs, &weak).unwrap().rest_lengths;
    assert_ne!(exact, other);
    // The plan is predicted with the given model: x_1 = A x_0 + B u_0 + c.
    let (u_plan, x_plan) = p.last_plan();
    for i in 0..6 {
        let mut v = weak.c[i];
        for j in 0..6 {
            v += weak.a[(i, j)] * task.initial_state()[j];
        }
        for j in 0..4 {
            v += weak.b[(i, j)] * u_plan[0][j];
        }
        assert!((v - x_plan[0][i]).abs() <= 1e-12 * (1.0 + v.abs()), "state {i}");
    }
}

#[test]
fn from_linearization_checks_shapes() {
    let lin = |ns_value: usize, a: (usize, usize), b: (usize, usize)| Linearization {
        value: vec![0.0; ns_value],
        a: nalgebra::DMatrix::zeros(a.0, a.1),
        b: nalgebra::DMatrix::zeros(b.0, b.1),
    };
    let (x, u) = (vec![0.0; 6], vec![0.0; 4]);
    let cases = [
        (lin(5, (6, 6), (6, 4)), "value"),
        (lin(6, (6, 5), (6, 4)), "A"),
        (lin(6, (5, 6), (6, 4)), "A"),
        (lin(6, (6, 6), (6, 3)), "B"),
        (lin(6, (6, 6), (5, 4)), "B"),
    ];
    for (l, which) in cases {
        match AffineModel::from_linearization(l, &x, &u) {
            Err(ControlError::Dimension { what, .. }) | Err(ControlError::Shape { what, .. }) => {
                assert_eq!(what, which);
            }
            other => panic!("{which}: {other:?}"),
        }
    }
    assert!(AffineModel::from_linearization(lin(6, (6, 6), (6, 4)), &x, &u).is_ok());
}

#[test]
fn malformed_models_are_typed_errors_and_leave_the_policy_unchanged() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let mut p = mpc(&task);
    let mut fresh = mpc(&task);
    let obs = Observation {
        state: task.initial_state(),
        step: 0,
        task: &task,
    };
    let good = native_model(&task, &p, &obs);
    // Take one step first, so "unchanged" covers the remembered input and plan.
    let u0 = p.act_with_model(&obs, &good).unwrap().rest_lengths;
    assert_eq!(u0, fresh.act(&obs).unwrap().rest_lengths);
    let mut spine = Spine::with_state(task.params().clone(), task.initial_state()).unwrap();
    spine.control_step(&u0).unwrap();
    let x1 = spine.state().to_vec();
    let obs1 = Observation {
        state: &x1,
        step: 1,
        task: &task,
    };

    let mut bad_models: Vec<(AffineModel, &str)> = Vec::new();
    let mut m = good.clone();
    m.a = nalgebra::DMatrix::zeros(6, 5);
    bad_models.push((m, "shape A"));
    let mut m = good.clone();
    m.b = nalgebra::DMatrix::zeros(6, 3);
    bad_models.push((m, "shape B"));
    let mut m = good.clone();
    m.c.pop();
    bad_models.push((m, "length c"));
    for (what, bad) in [("A", f64::NAN), ("B", f64::INFINITY), ("c", f64::NEG_INFINITY)] {
        let mut m = good.clone();
        match what {
            "A" => m.a[(2, 3)] = bad,
            "B" => m.b[(2, 3)] = bad,
            _ => m.c[2] = bad,
        }
        bad_models.push((m, what));
    }
    for (m, label) in &bad_models {
        let e = p.act_with_model(&obs1, m).unwrap_err();
        match (*label, &e) {
            (
                "shape A",
                ControlError::Shape {
                    what: "A",
                    expected: (6, 6),
                    got: (6, 5),
                },
            )
            | (
                "shape B",
                ControlError::Shape {
                    what: "B",
                    expected: (6, 4),
                    got: (6, 3),
                },
            )
            | (
                "length c",
                ControlError::Dimension {
                    what: "c",
                    expected: 6,
                    got: 5,
                },
            ) => {}
            (
                "A",
                ControlError::NonFiniteModel {
                    what: "A",
                    row: 2,
                    col: 3,
                    ..
                },
            )
            | (
                "B",
                ControlError::NonFiniteModel {
                    what: "B",
                    row: 2,
                    col: 3,
                    ..
                },
            )
            | (
                "c",
                ControlError::NonFiniteModel {
                    what: "c",
                    row: 2,
                    col: 0,
                    ..
                },
            ) => {}
            _ => panic!("{label}: {e:?}"),
        }
        assert!(!e.to_string().is_empty());
    }
    // A bad observation is refused before the model is looked at.
    let short = vec![0.0; 5];
    let obs_short = Observation { state: &short, ..obs1 };
    assert!(matches!(
        p.act_with_model(&obs_short, &good),
        Err(ControlError::Dimension { what: "state", .. })
    ));
    // Nothing of the refused calls stuck: the next step equals the untouched policy's.
    assert_eq!(p.linearization_input(&obs1), &u0[..]);
    let m1 = native_model(&task, &p, &obs1);
    assert_eq!(
        p.act_with_model(&obs1, &m1).unwrap().rest_lengths,
        fresh.act(&obs1).unwrap().rest_lengths
    );
}

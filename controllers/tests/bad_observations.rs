//! Misuse gives typed errors, never a panic: wrong state length, non-finite entries, a task
//! of another shape, unknown names and invalid configurations.

use ultraspine_controllers::{
    ControlError, Observation, Policy, ReferenceMpc, ReferenceMpcConfig, SmoothingMpc, SmoothingMpcConfig,
    policy_by_name,
};
use ultraspine_core::{Task, TaskName};

fn all_policies(task: &Task) -> Vec<Box<dyn Policy>> {
    ultraspine_controllers::POLICY_NAMES
        .iter()
        .map(|n| policy_by_name(n, task).unwrap())
        .collect()
}

#[test]
fn wrong_dimension_is_a_typed_error() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    for mut p in all_policies(&task) {
        let short = vec![0.0; 5];
        let obs = Observation {
            state: &short,
            step: 0,
            task: &task,
        };
        match p.act(&obs) {
            Err(ControlError::Dimension {
                what: "state",
                expected: 6,
                got: 5,
            }) => {}
            other => panic!("{}: {other:?}", p.name()),
        }
    }
}

#[test]
fn non_finite_state_is_a_typed_error() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for mut p in all_policies(&task) {
            let mut x = task.initial_state().to_vec();
            x[4] = bad;
            let obs = Observation {
                state: &x,
                step: 0,
                task: &task,
            };
            match p.act(&obs) {
                Err(ControlError::NonFinite { index: 4, .. }) => {}
                other => panic!("{}: {other:?}", p.name()),
            }
        }
    }
}

#[test]
fn task_of_another_shape_is_refused() {
    let task2 = Task::new(TaskName::Bend2d, 1).unwrap();
    let task3 = Task::new(TaskName::Bend3d, 1).unwrap();
    for mut p in all_policies(&task2) {
        let obs = Observation {
            state: task3.initial_state(),
            step: 0,
            task: &task3,
        };
        assert!(
            matches!(p.act(&obs), Err(ControlError::TaskMismatch(_))),
            "{}",
            p.name()
        );
    }
}

#[test]
fn unknown_policy_and_invalid_configs_are_refused() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    assert!(matches!(
        policy_by_name("pid", &task),
        Err(ControlError::UnknownPolicy(_))
    ));
    let bad_ref = [
        ReferenceMpcConfig {
            horizon: 0,
            ..Default::default()
        },
        ReferenceMpcConfig {
            u_min: 0.0,
            ..Default::default()
        },
        ReferenceMpcConfig {
            r: f64::NAN,
            ..Default::default()
        },
        ReferenceMpcConfig {
            state_weights: Some(vec![1.0; 3]),
            ..Default::default()
        },
    ];
    for cfg in bad_ref {
        assert!(ReferenceMpc::new(&task, cfg.clone()).is_err(), "{cfg:?}");
    }
    let bad_smooth = [
        SmoothingMpcConfig {
            u_max: 0.001,
            ..Default::default()
        },
        SmoothingMpcConfig {
            input_step_limit: -1.0,
            ..Default::default()
        },
        SmoothingMpcConfig {
            solver: ultraspine_controllers::SolverOptions {
                time_limit_s: 0.0,
                ..Default::default()
            },
            ..Default::default()
        },
    ];
    for cfg in bad_smooth {
        assert!(SmoothingMpc::new(&task, cfg).is_err(), "{cfg:?}");
    }
}

#[test]
fn policies_can_move_between_threads() {
    fn assert_send<T: Send>() {}
    assert_send::<ultraspine_controllers::SmoothingMpc>();
    assert_send::<ultraspine_controllers::ReferenceMpc>();
    assert_send::<ultraspine_controllers::Feedforward>();
    assert_send::<ultraspine_controllers::ZeroChange>();
}

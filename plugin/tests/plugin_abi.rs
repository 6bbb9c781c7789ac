//! The C ABI end to end: the example PD plugin (plugin/examples/pd_policy.c) is compiled with
//! the system C compiler against the header, loaded at run time and run on real tasks; plugins
//! with another ABI version, other dimensions or no ABI at all are refused with a message.

use std::path::{Path, PathBuf};
use std::process::Command;

use ultraspine_controllers::{ControlError, Feedforward, Policy, RunError, RunOptions, run_episode};
use ultraspine_core::{Task, TaskName};
use ultraspine_plugin::{PluginError, PluginPolicy};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Compile `source` into a shared library named `name` with extra `defines`.
fn build(source: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.so"));
    let status = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .args(["-shared", "-fPIC", "-O2", "-std=c99", "-Wall", "-Werror", "-I"])
        .arg(root().join("include"))
        .args(defines)
        .arg(source)
        .arg("-o")
        .arg(&out)
        .status()
        .expect("a C compiler (cc) is needed to build the example plugin");
    assert!(status.success(), "compiling {} failed", source.display());
    out
}

fn pd_plugin() -> PathBuf {
    build(&root().join("examples/pd_policy.c"), "pd_policy", &[])
}

#[test]
fn pd_plugin_runs_as_a_policy_and_tracks() {
    let path = pd_plugin();
    for (name, n) in [(TaskName::Bend2d, 1), (TaskName::Bend3d, 3)] {
        let task = Task::new(name, n).unwrap();
        let mut plugin = PluginPolicy::load(&path, &task).unwrap();
        assert_eq!(plugin.name(), "plugin:pd_policy");
        let options = RunOptions {
            steps: Some(200),
            ..RunOptions::default()
        };
        let ep = run_episode(&task, &mut plugin, &options).unwrap();
        let m = &ep.metrics;
        assert_eq!(m.solver_failures, 0, "{name}: {m:?}");
        assert!(
            m.top_rms_position_error_m.is_finite() && m.top_rms_position_error_m < 0.05,
            "{name}: {m:?}"
        );
        // The PD correction acts: the inputs differ from the open-loop reference input.
        let mut ff = Feedforward::new(&task);
        let ep_ff = run_episode(&task, &mut ff, &options).unwrap();
        assert_ne!(ep.inputs, ep_ff.inputs, "{name}: the plugin did nothing");
        // Deterministic: a second instance gives the same episode bit for bit.
        let mut again = PluginPolicy::load(&path, &task).unwrap();
        let ep2 = run_episode(&task, &mut again, &options).unwrap();
        assert_eq!(ep.inputs, ep2.inputs);
    }
}

#[test]
fn plugin_of_another_abi_version_is_refused() {
    let path = build(
        &root().join("examples/pd_policy.c"),
        "pd_wrong_abi",
        &["-DPD_WRONG_ABI"],
    );
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let err = PluginPolicy::load(&path, &task).err().expect("refused");
    assert!(
        matches!(
            err,
            PluginError::AbiVersion {
                found: 42,
                expected: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("ABI version 42"), "{err}");
}

#[test]
fn plugin_of_other_dimensions_is_refused() {
    let path = build(
        &root().join("examples/pd_policy.c"),
        "pd_wrong_dims",
        &["-DPD_WRONG_DIMS"],
    );
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let err = PluginPolicy::load(&path, &task).err().expect("refused");
    assert!(
        matches!(
            err,
            PluginError::Dimensions {
                plugin_states: 7,
                plugin_cables: 5,
                task_states: 6,
                task_cables: 4,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn missing_file_and_foreign_library_are_refused() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let err = PluginPolicy::load(Path::new("/nonexistent/policy.so"), &task)
        .err()
        .expect("refused");
    assert!(
        matches!(err, PluginError::Load { .. }) && err.to_string().contains("/nonexistent/policy.so"),
        "{err}"
    );
    // A shared library without the ABI.
    let src = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("not_a_policy.c");
    std::fs::write(&src, "int some_other_function(void) { return 3; }\n").unwrap();
    let path = build(&src, "not_a_policy", &[]);
    let err = PluginPolicy::load(&path, &task).err().expect("refused");
    assert!(
        matches!(
            err,
            PluginError::MissingSymbol {
                symbol: "ultraspine_policy_abi_version",
                ..
            }
        ),
        "{err}"
    );
    // A file that is not a shared library at all: the loader's reason is in the message.
    let err = PluginPolicy::load(&src, &task).err().expect("refused");
    assert!(matches!(err, PluginError::Load { .. }), "{err}");
    assert!(err.to_string().contains("file too short"), "{err}");
}

#[test]
fn a_plugin_the_loader_refuses_is_reported_with_the_loaders_reason() {
    // A plugin linked against a library that is gone: dlopen fails, and says which.
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("missing_dependency");
    std::fs::create_dir_all(&dir).unwrap();
    let dep_src = dir.join("dep.c");
    std::fs::write(&dep_src, "int ultraspine_test_dep(void) { return 1; }\n").unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let dep = dir.join("libultraspine_test_dep.so");
    let ok = Command::new(&cc)
        .args(["-shared", "-fPIC", "-o"])
        .arg(&dep)
        .arg(&dep_src)
        .status()
        .unwrap();
    assert!(ok.success());
    let plugin = dir.join("needs_dep.so");
    let ok = Command::new(&cc)
        .args(["-shared", "-fPIC", "-std=c99", "-I"])
        .arg(root().join("include"))
        .arg(root().join("examples/pd_policy.c"))
        .arg("-L")
        .arg(&dir)
        .args(["-Wl,--no-as-needed", "-lultraspine_test_dep", "-o"])
        .arg(&plugin)
        .status()
        .unwrap();
    assert!(ok.success());
    std::fs::remove_file(&dep).unwrap();
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let err = PluginPolicy::load(&plugin, &task).err().expect("refused");
    let text = err.to_string();
    assert!(matches!(err, PluginError::Load { .. }), "{text}");
    assert!(
        text.contains("libultraspine_test_dep.so: cannot open shared object file"),
        "{text}"
    );
}

#[test]
fn a_failing_plugin_fails_the_episode_at_that_step_with_the_reason() {
    let task = Task::new(TaskName::Bend2d, 1).unwrap();
    let options = RunOptions {
        steps: Some(10),
        ..RunOptions::default()
    };
    let cases = [
        ("pd_fail_at_5", "-DPD_FAIL_AT_STEP=5", 5, "act returned error code 2"),
        (
            "pd_nan_at_5",
            "-DPD_NAN_AT_STEP=5",
            5,
            "act returned a non-finite rest length: cable 3 is NaN m",
        ),
        (
            "pd_negative_at_5",
            "-DPD_NEGATIVE_AT_STEP=5",
            5,
            "act returned a non-positive rest length: cable 0 is -0.01 m",
        ),
        ("pd_fail_reset", "-DPD_FAIL_RESET", 0, "reset returned error code 3"),
    ];
    for (name, define, at, reason) in cases {
        let path = build(&root().join("examples/pd_policy.c"), name, &[define]);
        let mut plugin = PluginPolicy::load(&path, &task).unwrap();
        let err = run_episode(&task, &mut plugin, &options).expect_err("the episode fails");
        match &err {
            RunError::Policy {
                step,
                source: ControlError::External { policy, message, .. },
            } => {
                assert_eq!(*step, at, "{err}");
                assert_eq!(policy, &format!("plugin:{name}"));
                assert_eq!(message, reason);
            }
            other => panic!("expected the plugin's failure, got {other}"),
        }
    }
}

#[test]
fn a_plugin_state_of_another_shape_is_refused_before_the_plugin_runs() {
    let path = pd_plugin();
    let mut plugin = PluginPolicy::load(&path, &Task::new(TaskName::Bend2d, 1).unwrap()).unwrap();
    // A state of another model shape is a typed error, not a call into the plugin.
    let task3 = Task::new(TaskName::Bend3d, 3).unwrap();
    let obs = ultraspine_controllers::Observation {
        state: task3.initial_state(),
        step: 0,
        task: &task3,
    };
    assert!(plugin.act(&obs).is_err());
}

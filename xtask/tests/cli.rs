//! The packager's command line refuses what it cannot do before it builds anything.
//!
//! (These tests also make `cargo test` link the `xtask` binary, with the workspace's features:
//! `make test` runs that binary to package the FMUs, where `cargo run -p xtask` alone would
//! resolve the dependencies' features for xtask only and compile nalgebra, clarabel and the
//! core a second time; see mk/fmu.mk.)

use std::process::Command;

fn xtask(args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn an_unknown_or_missing_command_prints_the_usage_and_fails() {
    for args in [&["bogus"][..], &[]] {
        let (code, err) = xtask(args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(
            err.contains("usage: cargo run -p xtask -- <xml|check-xml|fmu"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn a_malformed_glibc_version_is_refused_before_any_build() {
    for (args, message) in [
        (&["fmu", "--glibc"][..], "--glibc needs a version"),
        (&["fmu", "--glibc", "2.x"], "expected MAJOR.MINOR"),
        (&["fmu", "--glibc", "2.17.1"], "expected MAJOR.MINOR"),
    ] {
        let (code, err) = xtask(args);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        assert!(err.starts_with("xtask: ") && err.contains(message), "{args:?}: {err}");
        assert!(!err.contains("Compiling"), "{args:?}: {err}");
    }
}

//! Issue 14, "FMUs that survive every importer's workflow and every bad state", in process.
//!
//! What broke: a state deserialized into a fresh instance left it in `Instantiated`, so
//! fmusim's restart workflow failed with "illegal call sequence" (the phase was not part of the
//! state); deserialization trusted rest lengths, times and the step count; FMU states the
//! importer still held at FreeInstance leaked; an internal step of 1e-300 s, a huge
//! communication step or a step past the stop time ran unbounded or silently; non-finite
//! outputs and derivatives came back with OK; several messages lacked the function prefix.
//! The FMI 2 paths that need the importer's (variadic) logger are tested through fmpy in
//! `fmu/tests/python/test_fmu_issue14.py`, which also restarts in a new process.

mod common;

use std::ffi::{CString, c_void};

use common::*;
use ultraspine_fmu::fmi2;
use ultraspine_fmu::fmi3::*;
use ultraspine_fmu::serial::{self, Decoded};
use ultraspine_fmu::vars::{ModelId, VariableId};

fn input_at(m: ModelId, k: usize) -> Vec<f64> {
    m.start_rest_lengths()
        .iter()
        .enumerate()
        .map(|(j, r)| r * (1.0 - 0.03 * ultraspine_core::math::sin((k as f64) * 0.7 + j as f64).abs()))
        .collect()
}

/// Steps `k0..k1` of the scenario (inputs vary per step), every output after every step.
fn run(f: &mut Fmu3, k0: usize, k1: usize, dt: f64) -> Vec<u64> {
    let rest = rest_vrs(f.model);
    let mut out = Vec::new();
    for k in k0..k1 {
        assert_eq!(f.set_f64(&rest, &input_at(f.model, k)), 0, "{:?}", f.messages());
        assert_eq!(f.do_step(dt), 0, "{:?}", f.messages());
        out.extend(f.outputs().iter().map(|v| v.to_bits()));
    }
    out
}

fn with_noise(f: &mut Fmu3) {
    assert_eq!(f.enter_init(), 0);
    let (vr, on) = ([VariableId::Noise.vr()], [true]);
    // SAFETY: matching lengths.
    assert_eq!(unsafe { fmi3SetBoolean(f.handle, vr.as_ptr(), 1, on.as_ptr(), 1) }, 0);
    assert_eq!(f.exit_init(), 0);
}

fn set_i32(f: &mut Fmu3, kind: VariableId, v: i32) -> i32 {
    f.set_i32(&[kind.vr()], &[v])
}

/// A Model Exchange or Co-Simulation FMI 3 instance with debug logging on, in the harness's
/// log (so informational messages are recorded too).
fn logged(m: ModelId, model_exchange: bool) -> Fmu3 {
    let mut f = Fmu3::new(m);
    // SAFETY: the harness's live handle, freed once (replaced below).
    unsafe { fmi3FreeInstance(f.handle) };
    let name = CString::new("logged").unwrap();
    let tok = CString::new(m.token()).unwrap();
    let env = &*f.log as *const Log as *mut c_void;
    // SAFETY: valid strings; the log outlives the instance (both owned by `f`).
    f.handle = unsafe {
        if model_exchange {
            fmi3InstantiateModelExchange(
                name.as_ptr(),
                tok.as_ptr(),
                std::ptr::null(),
                false,
                true,
                env,
                Some(log_cb),
            )
        } else {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                tok.as_ptr(),
                std::ptr::null(),
                false,
                true,
                false,
                false,
                std::ptr::null(),
                0,
                env,
                Some(log_cb),
                std::ptr::null(),
            )
        }
    };
    assert!(!f.handle.is_null());
    f
}

#[test]
fn a_state_deserialized_into_a_fresh_instance_continues_without_further_calls_fmi3() {
    for m in ModelId::ALL {
        let dt = 0.01;
        let mut a = Fmu3::new(m);
        with_noise(&mut a);
        let first = run(&mut a, 0, 30, dt);
        let s = a.get_state();
        let bytes = a.serialize(s);
        let t_restart = a.t;
        let uninterrupted = run(&mut a, 30, 60, dt);
        assert!(!first.is_empty());

        // fmusim's restart: instantiate, deserialize, set, and straight on with get/doStep.
        let mut b = Fmu3::new(m);
        let s2 = b.deserialize(&bytes).unwrap();
        assert_eq!(b.set_state(s2), 0, "{:?}", b.messages());
        let mut x = [0.0];
        // SAFETY: matching lengths.
        let st = unsafe { fmi3GetFloat64(b.handle, [VariableId::State(0).vr()].as_ptr(), 1, x.as_mut_ptr(), 1) };
        assert_eq!(st, 0, "{:?}", b.messages());
        b.t = t_restart;
        let restarted = run(&mut b, 30, 60, dt);
        assert_eq!(restarted, uninterrupted, "{m:?}: the restart is bit-identical");
        assert_eq!(b.get_f64(&[VariableId::Time.vr()]), a.get_f64(&[VariableId::Time.vr()]));

        // A state taken in step mode does not fit a Model Exchange instance.
        let mut me = logged(m, true);
        assert_eq!(me.deserialize(&bytes), Err(3));
        assert!(me.last_message().contains("phase Step"), "{}", me.last_message());
    }
}

#[test]
fn setting_a_state_restores_the_phase_it_was_taken_in() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    let before_init = f.get_state();
    f.init();
    assert_eq!(f.do_step(1e-3), 0);
    let running = f.get_state();
    // SAFETY: live handle.
    assert_eq!(unsafe { fmi3Terminate(f.handle) }, 0);
    assert_eq!(f.do_step(1e-3), 3, "terminated");
    assert_eq!(f.set_state(running), 0);
    assert_eq!(f.do_step(1e-3), 0, "{:?}", f.messages());
    // Back to before initialization: doStep is illegal again, initialization legal.
    assert_eq!(f.set_state(before_init), 0);
    f.t = 0.0;
    assert_eq!(f.do_step(1e-3), 3);
    f.init();
    assert_eq!(f.do_step(1e-3), 0);
}

#[test]
fn a_state_deserialized_into_a_fresh_instance_continues_without_further_calls_fmi2() {
    let functions = fmi2::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("fmi2").unwrap();
    for m in ModelId::ALL {
        let guid = CString::new(m.token()).unwrap();
        let outs = output_vrs(m);
        let rest = rest_vrs(m);
        let dt = 0.01;
        // SAFETY: valid arguments throughout; handles freed once.
        unsafe {
            let new = || fmi2::fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &functions, 0, 0);
            let run = |c: fmi2::fmi2Component, k0: usize, k1: usize| -> Vec<u64> {
                let mut all = Vec::new();
                let mut y = vec![0.0; outs.len()];
                for k in k0..k1 {
                    let u = input_at(m, k);
                    assert_eq!(fmi2::fmi2SetReal(c, rest.as_ptr(), rest.len(), u.as_ptr()), 0);
                    assert_eq!(fmi2::fmi2DoStep(c, k as f64 * dt, dt, 1), 0);
                    assert_eq!(fmi2::fmi2GetReal(c, outs.as_ptr(), outs.len(), y.as_mut_ptr()), 0);
                    all.extend(y.iter().map(|v| v.to_bits()));
                }
                all
            };
            let a = new();
            assert_eq!(fmi2::fmi2SetupExperiment(a, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2::fmi2EnterInitializationMode(a), 0);
            assert_eq!(fmi2::fmi2ExitInitializationMode(a), 0);
            run(a, 0, 30);
            let mut s: fmi2::fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2::fmi2GetFMUstate(a, &mut s), 0);
            let mut n = 0;
            assert_eq!(fmi2::fmi2SerializedFMUstateSize(a, s, &mut n), 0);
            let mut bytes = vec![0 as std::ffi::c_char; n];
            assert_eq!(fmi2::fmi2SerializeFMUstate(a, s, bytes.as_mut_ptr(), n), 0);
            let uninterrupted = run(a, 30, 60);
            fmi2::fmi2FreeInstance(a);

            let b = new();
            let mut s2: fmi2::fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2::fmi2DeSerializeFMUstate(b, bytes.as_ptr(), n, &mut s2), 0);
            assert_eq!(fmi2::fmi2SetFMUstate(b, s2), 0);
            assert_eq!(run(b, 30, 60), uninterrupted, "{m:?}");
            // b still holds s2: FreeInstance frees it (no FreeFMUstate after FreeInstance).
            fmi2::fmi2FreeInstance(b);
        }
    }
}

/// Each bad field of an otherwise valid state, re-encoded with a correct checksum: refused
/// with Error and a message naming the field, the instance unchanged and still usable.
#[test]
fn deserialization_refuses_every_bad_field_with_a_message_naming_it() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    f.init();
    run(&mut f, 0, 3, 0.01);
    let s = f.get_state();
    let good = serial::decode(&f.serialize(s), m).unwrap();
    type Edit = fn(&mut Decoded);
    let cases: [(Edit, &str); 16] = [
        (|d| d.u[0] = f64::NAN, "rest_length[1] = NaN: not finite"),
        (|d| d.u[1] = f64::INFINITY, "rest_length[2] = inf: not finite"),
        (|d| d.u[2] = f64::NEG_INFINITY, "rest_length[3] = -inf: not finite"),
        (
            |d| d.u[3] = 0.0,
            "rest_length[4] = 0: must be > 0 in the physical variant",
        ),
        (
            |d| d.u[0] = -1.0,
            "rest_length[1] = -1: must be > 0 in the physical variant",
        ),
        (|d| d.start_time = f64::NAN, "startTime = NaN: not finite"),
        (|d| d.start_time = f64::INFINITY, "startTime = inf: not finite"),
        (|d| d.start_time = f64::NEG_INFINITY, "startTime = -inf: not finite"),
        (
            |d| d.stop_time = Some(-0.5),
            "stopTime = -0.5: must be finite and >= startTime = 0",
        ),
        (|d| d.stop_time = Some(f64::NAN), "stopTime = NaN: must be finite"),
        (
            |d| d.steps = u64::MAX,
            "internal steps taken = 18446744073709551615: time t0 + n h",
        ),
        (
            |d| d.steps = 9_000_000_000_000_001,
            "internal steps taken = 9000000000000001",
        ),
        (
            |d| d.stop_time = Some(0.02),
            "internal steps taken = 30: time t0 + n h = 0.03 is past stopTime = 0.02",
        ),
        (
            |d| d.cfg.internal_step = 1e-12,
            "internal_step = 0.000000000001: must be >= 1e-9 s",
        ),
        (
            |d| d.cfg.max_steps = 0,
            "max_internal_steps_per_communication_step = 0: must be >= 1",
        ),
        (
            |d| d.stream_position = Some(3),
            "noise stream position does not match noise",
        ),
    ];
    let before = f.outputs();
    for (edit, text) in cases {
        let mut d = good.clone();
        edit(&mut d);
        let bytes = serial::encode(&d);
        assert_eq!(f.deserialize(&bytes), Err(3), "{text}");
        let msg = f.last_message();
        assert!(
            msg.starts_with("fmi3DeserializeFMUState: serialized state rejected: ") && msg.contains(text),
            "expected {text:?} in {msg:?}"
        );
        assert_eq!(f.outputs(), before, "{text}: the instance is unchanged");
    }
    // The legacy variant accepts negative rest lengths (as its setter does), not NaN.
    let mut d = good.clone();
    d.cfg.variant = 1;
    d.u[0] = -1.0;
    let ok = f.deserialize(&serial::encode(&d)).unwrap();
    f.free_state(ok);
    assert_eq!(run(&mut f, 3, 4, 0.01).len(), output_vrs(m).len(), "still usable");
}

#[test]
fn states_are_owned_by_their_instance_and_unknown_handles_are_refused() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    f.init();
    let s = f.get_state();
    let mut copy = s;
    f.free_state(s);
    // A freed state: every use is an Error with a message, never a dereference.
    assert_eq!(f.set_state(copy), 3);
    assert!(
        f.last_message().contains("is not a state of this instance"),
        "{}",
        f.last_message()
    );
    // SAFETY: the function only looks the handle up.
    assert_eq!(unsafe { fmi3FreeFMUState(f.handle, &mut copy) }, 3);
    let mut n = 0;
    // SAFETY: as above.
    assert_eq!(unsafe { fmi3SerializedFMUStateSize(f.handle, copy, &mut n) }, 3);
    // Another instance's state is refused too.
    let mut g = Fmu3::new(m);
    g.init();
    let gs = g.get_state();
    assert_eq!(f.set_state(gs), 3);
    // States still held at FreeInstance are freed with it (RSS checked in test_fmu_issue14.py).
    let _held = [f.get_state(), f.get_state()];
}

#[test]
fn an_internal_step_below_the_floor_is_refused() {
    let mut f = Fmu3::new(ModelId::Spine2D);
    f.enter_init();
    for h in [1e-10, 1e-300, 0.5e-9] {
        assert_eq!(f.set_f64(&[VariableId::InternalStep.vr()], &[h]), 3);
        let msg = f.last_message();
        assert!(
            msg.starts_with("fmi3SetFloat64: internal_step = ") && msg.contains("must be >= 1e-9 s"),
            "{msg}"
        );
    }
    assert_eq!(
        f.set_f64(&[VariableId::InternalStep.vr()], &[1e-9]),
        0,
        "the floor itself is fine"
    );
}

#[test]
fn a_communication_step_needing_too_many_internal_steps_is_refused() {
    let m = ModelId::Spine2D;
    let h = 1e-3;
    // The default limit (10^7): 10^5 s of the 2D model is refused at once, nothing done.
    let mut f = Fmu3::new(m);
    f.init();
    let before = f.outputs();
    assert_eq!(f.do_step(1e5), 3);
    let msg = f.last_message();
    assert!(
        msg.contains("fmi3DoStep: communicationStepSize = 100000 needs 100000000 internal steps")
            && msg.contains("max_internal_steps_per_communication_step = 10000000"),
        "{msg}"
    );
    assert_eq!(f.outputs(), before);
    // A lower limit, set as the parameter.
    let mut g = Fmu3::new(m);
    g.enter_init();
    assert_eq!(set_i32(&mut g, VariableId::MaxSteps, 0), 3);
    assert!(
        g.last_message()
            .contains("max_internal_steps_per_communication_step = 0: must be >= 1")
    );
    assert_eq!(set_i32(&mut g, VariableId::MaxSteps, 100), 0);
    assert_eq!(g.exit_init(), 0);
    assert_eq!(g.do_step(101.0 * h), 3);
    assert!(
        g.last_message().contains("needs 101 internal steps"),
        "{}",
        g.last_message()
    );
    assert_eq!(g.do_step(100.0 * h), 0);
    let mut v = [0];
    // SAFETY: matching lengths.
    let st = unsafe { fmi3GetInt32(g.handle, [VariableId::MaxSteps.vr()].as_ptr(), 1, v.as_mut_ptr(), 1) };
    assert_eq!((st, v[0]), (0, 100));
    // Fixed: not settable while stepping.
    assert_eq!(set_i32(&mut g, VariableId::MaxSteps, 1000), 3);
}

#[test]
fn a_step_past_a_defined_stop_time_is_an_error() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    assert_eq!(
        // SAFETY: live handle.
        unsafe { fmi3EnterInitializationMode(f.handle, false, 0.0, 0.0, true, 0.05) },
        0
    );
    assert_eq!(f.exit_init(), 0);
    // Five steps of 0.01 end at the stop time (the master's accumulated t is tolerated).
    for _ in 0..5 {
        assert_eq!(f.do_step(0.01), 0, "{:?}", f.messages());
    }
    let before = f.outputs();
    assert_eq!(f.do_step(0.001), 3);
    let msg = f.last_message();
    assert!(
        msg.starts_with("fmi3DoStep: currentCommunicationPoint + communicationStepSize = ")
            && msg.contains("is past the stop time 0.05"),
        "{msg}"
    );
    assert_eq!(f.outputs(), before);
    // Without a defined stop time there is no such limit.
    let mut g = Fmu3::new(m);
    g.init();
    assert_eq!(g.do_step(0.06), 0);
}

/// Outputs and derivatives that overflow (a state far outside the model's range) come back
/// as Discard with a message naming the variable, never as OK.
#[test]
fn non_finite_outputs_and_derivatives_are_discarded_with_a_message() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    f.enter_init();
    assert_eq!(f.set_f64(&[VariableId::InitialState(0).vr()], &[1e307]), 0);
    assert_eq!(f.exit_init(), 0);
    let mut v = [0.0];
    // SAFETY: matching lengths.
    let st = unsafe { fmi3GetFloat64(f.handle, [VariableId::Tension(0).vr()].as_ptr(), 1, v.as_mut_ptr(), 1) };
    assert_eq!(st, 2, "{:?}", f.messages());
    let msg = f.last_message();
    assert!(
        msg.starts_with("fmi3GetFloat64: tension[1] = ") && msg.contains("is not finite"),
        "{msg}"
    );
    // The state itself is finite and readable.
    assert_eq!(f.get_f64(&[VariableId::State(0).vr()]), [1e307]);

    let me = logged(m, true);
    // SAFETY: live handle.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(me.handle, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(me.handle), 0);
        assert_eq!(fmi3EnterContinuousTimeMode(me.handle), 0);
        let mut x = m.start_state();
        x[0] = 1e307;
        assert_eq!(fmi3SetContinuousStates(me.handle, x.as_ptr(), x.len()), 0);
        let mut dx = vec![0.0; x.len()];
        assert_eq!(
            fmi3GetContinuousStateDerivatives(me.handle, dx.as_mut_ptr(), dx.len()),
            2
        );
    }
    let msg = me.last_message();
    assert!(
        msg.starts_with("fmi3GetContinuousStateDerivatives: der(state[") && msg.contains("is not finite"),
        "{msg}"
    );
}

#[test]
fn messages_carry_the_function_prefix() {
    let m = ModelId::Spine2D;
    let (_, msgs) = Fmu3::try_new(m, "{wrong}");
    assert!(
        msgs[0].starts_with("fmi3InstantiateCoSimulation: wrong GUID / instantiation token"),
        "{msgs:?}"
    );
    let (_, msgs) = Fmu3::try_new(m, "");
    assert_eq!(
        msgs,
        ["fmi3InstantiateCoSimulation: missing GUID / instantiation token"]
    );

    let mut f = logged(m, false);
    // SAFETY: live handle.
    unsafe {
        assert_eq!(
            fmi3EnterInitializationMode(f.handle, false, 0.0, f64::NAN, false, 0.0),
            3
        );
        assert_eq!(
            f.last_message(),
            "fmi3EnterInitializationMode: startTime = NaN: not finite"
        );
        assert_eq!(fmi3EnterInitializationMode(f.handle, false, 0.0, 1.0, true, 0.5), 3);
        assert_eq!(
            f.last_message(),
            "fmi3EnterInitializationMode: stopTime = 0.5: must be finite and >= startTime = 1"
        );
    }
    f.init();
    assert!(
        f.messages()
            .iter()
            .any(|s| s == "fmi3ExitInitializationMode: initialized at t = 0 with h = 0.001 s"),
        "{:?}",
        f.messages()
    );
    f.t = 0.5;
    assert_eq!(f.do_step(1e-3), 3);
    assert!(
        f.last_message()
            .starts_with("fmi3DoStep: currentCommunicationPoint = 0.5 does not match")
    );
    f.t = 0.0;
    // Directional derivatives: both count rules say "must equal".
    let mut out = [0.0; 2];
    // SAFETY: the counts are deliberately inconsistent; nothing is read or written.
    let st = unsafe {
        fmi3GetDirectionalDerivative(
            f.handle,
            [VariableId::State(0).vr(), VariableId::State(1).vr()].as_ptr(),
            2,
            [VariableId::State(0).vr()].as_ptr(),
            1,
            [1.0].as_ptr(),
            1,
            out.as_mut_ptr(),
            1,
        )
    };
    assert_eq!(st, 3);
    assert_eq!(
        f.last_message(),
        "fmi3GetDirectionalDerivative: nSeed = 1 must equal nKnowns = 1 and nSensitivity = 1 must equal nUnknowns = 2"
    );
    assert!(f.messages().iter().all(|s| s.starts_with("fmi3")), "{:?}", f.messages());

    // Model Exchange does not use h, so the initialization line does not mention it.
    let me = logged(m, true);
    // SAFETY: live handle.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(me.handle, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(me.handle), 0);
    }
    assert_eq!(me.last_message(), "fmi3ExitInitializationMode: initialized at t = 0");
}

/// A step that is not a whole number of internal steps is rounded to the grid (as before) and
/// reported with a Warning message once per run; the call returns OK.
#[test]
fn a_rounded_communication_step_logs_one_warning_per_run() {
    let m = ModelId::Spine2D;
    let h = 1e-3;
    let mut f = Fmu3::new(m);
    f.init();
    let warnings = |f: &Fmu3| {
        f.log
            .lock()
            .unwrap()
            .iter()
            .filter(|(s, _)| *s == 1)
            .map(|m| m.1.clone())
            .collect::<Vec<_>>()
    };
    for _ in 0..10 {
        assert_eq!(f.do_step(h), 0);
    }
    // 0.1 accumulated by the master in steps of 0.01 is still a whole number of steps.
    for _ in 0..10 {
        assert_eq!(f.do_step(0.01), 0);
    }
    assert!(warnings(&f).is_empty(), "{:?}", warnings(&f));
    assert_eq!(f.do_step(2.4 * h), 0);
    assert_eq!(f.get_f64(&[VariableId::Time.vr()])[0], 0.0 + 112.0 * h);
    assert_eq!(f.do_step(2.4 * h), 0);
    let w = warnings(&f);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("fmi3DoStep: the step to t = ")
            && w[0].contains("is not a whole number of internal steps (h = 0.001 s)")
            && w[0].contains("nearest grid point t = 0.112"),
        "{w:?}"
    );
    // A new run reports again.
    assert_eq!(f.reset(), 0);
    f.init();
    assert_eq!(f.do_step(0.5 * h + 1e-4), 0);
    assert_eq!(warnings(&f).len(), 2);
}

//! The exported C API, driven in process: equality with the core, FMU state, reset and
//! instantiate cycles, threads, derivatives, bad inputs and illegal calls.

mod common;

use common::*;
use ultraspine_core::{Spine, SpineParams};
use ultraspine_fmu::fmi2;
use ultraspine_fmu::fmi3::*;
use ultraspine_fmu::vars::{ModelId, VariableId};

fn input_at(m: ModelId, k: usize, legacy: bool) -> Vec<f64> {
    let base = if legacy && m == ModelId::Spine3D {
        // The published 3D run uses retractions u (rest length r0 - u), some below zero.
        SpineParams::acc2017().nominal_rest_lengths()
    } else {
        m.start_rest_lengths()
    };
    base.iter()
        .enumerate()
        .map(|(j, r)| r * (1.0 - 0.05 * ultraspine_core::math::sin((k as f64) * 0.3 + j as f64).abs()))
        .collect()
}

/// The FMU's outputs equal the core's trajectory bit for bit (2D and 3D, both variants).
#[test]
fn outputs_equal_the_core_bit_for_bit() {
    for m in ModelId::ALL {
        for legacy in [false, true] {
            let params = match (m, legacy) {
                (ModelId::Spine2D, false) => SpineParams::spine2d(),
                (ModelId::Spine2D, true) => SpineParams::tcst2018(),
                (ModelId::Spine3D, false) => SpineParams::spine3d(3),
                (ModelId::Spine3D, true) => SpineParams::acc2017(),
            };
            let h = params.internal_step;
            let mut spine = Spine::new(params.clone()).unwrap();
            let mut f = Fmu3::new(m);
            assert_eq!(f.enter_init(), 0);
            if legacy {
                let integ = if m == ModelId::Spine2D { 0 } else { 2 };
                assert_eq!(
                    f.set_i32(&[VariableId::Variant.vr(), VariableId::Integrator.vr()], &[1, integ]),
                    0,
                    "{:?}",
                    f.messages()
                );
                assert_eq!(f.set_f64(&[VariableId::InternalStep.vr()], &[h]), 0);
            }
            assert_eq!(f.exit_init(), 0, "{:?}", f.messages());
            let rest = rest_vrs(m);
            for k in 0..40 {
                let u = input_at(m, k, legacy);
                assert_eq!(f.set_f64(&rest, &u), 0, "{:?}", f.messages());
                let n = 1 + k % 3;
                assert_eq!(f.do_step(n as f64 * h), 0, "{:?}", f.messages());
                spine.advance(&u, n as u64).unwrap();
                let out = f.outputs();
                let mut expect = spine.state().to_vec();
                expect.extend(spine.tensions(&u).unwrap());
                expect.extend(spine.cable_lengths());
                let same = out.iter().zip(&expect).all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(same, "{m:?} legacy={legacy} step {k}: {out:?} vs {expect:?}");
                assert_eq!(f.get_f64(&[VariableId::Time.vr()])[0].to_bits(), spine.time().to_bits());
            }
        }
    }
}

/// A communication step that is not a whole number of internal steps advances to the
/// nearest internal-step grid point; time stays on the grid.
#[test]
fn fractional_communication_steps_round_to_the_grid() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    f.init();
    let h = 1e-3;
    let time = |f: &mut Fmu3| f.get_f64(&[VariableId::Time.vr()])[0];
    assert_eq!(f.do_step(2.4 * h), 0);
    assert_eq!(time(&mut f), 2.0 * h);
    assert_eq!(f.do_step(0.4 * h), 0); // to 2.8 h → grid 3
    assert_eq!(time(&mut f), 3.0 * h);
    assert_eq!(f.do_step(0.2 * h), 0); // to 3.0 h
    assert_eq!(time(&mut f), 3.0 * h);
    // A master whose time is off by more than h/2 is refused.
    f.t = 0.1;
    assert_eq!(f.do_step(h), 3);
    assert!(
        f.last_message().contains("currentCommunicationPoint"),
        "{}",
        f.last_message()
    );
}

#[test]
fn get_set_state_and_serialization_reproduce_outputs() {
    for m in ModelId::ALL {
        let mut f = Fmu3::new(m);
        // Noise on: the disturbance stream is part of the state.
        assert_eq!(f.enter_init(), 0);
        let vr = [VariableId::Noise.vr()];
        let on = [true];
        // SAFETY: matching lengths.
        assert_eq!(unsafe { fmi3SetBoolean(f.handle, vr.as_ptr(), 1, on.as_ptr(), 1) }, 0);
        assert_eq!(f.exit_init(), 0);
        let dt = 1e-3;
        let rest = rest_vrs(m);
        f.set_f64(&rest, &input_at(m, 1, false));
        for _ in 0..3 {
            assert_eq!(f.do_step(dt), 0);
        }
        let s = f.get_state();
        let t0 = f.t;
        let run = |f: &mut Fmu3| {
            let mut all = Vec::new();
            for k in 0..5 {
                f.set_f64(&rest, &input_at(m, k, false));
                assert_eq!(f.do_step(dt), 0);
                all.extend(f.outputs());
            }
            all
        };
        let a = run(&mut f);
        assert_eq!(f.set_state(s), 0);
        f.t = t0;
        let b = run(&mut f);
        assert_eq!(a, b);
        // Serialize, free the instance, new instance, deserialize.
        let bytes = f.serialize(s);
        f.free_state(s);
        drop(f);
        let mut g = Fmu3::new(m);
        g.init();
        let s2 = g.deserialize(&bytes).unwrap();
        assert_eq!(g.set_state(s2), 0);
        g.t = t0;
        let c = run(&mut g);
        assert_eq!(a, c);
        // A corrupted or foreign state is refused with a message, the instance unchanged.
        let before = g.outputs();
        let mut bad = bytes.clone();
        bad[30] ^= 0x40;
        assert_eq!(g.deserialize(&bad), Err(3));
        assert!(g.last_message().contains("checksum"), "{}", g.last_message());
        let other = if m == ModelId::Spine2D {
            ModelId::Spine3D
        } else {
            ModelId::Spine2D
        };
        let mut h = Fmu3::new(other);
        h.init();
        assert_eq!(h.deserialize(&bytes), Err(3));
        assert!(h.last_message().contains(m.identifier()), "{}", h.last_message());
        assert_eq!(g.outputs(), before);
        g.free_state(s2);
    }
}

#[test]
fn reset_returns_to_the_post_instantiation_state_with_flat_memory() {
    let m = ModelId::Spine3D;
    let mut f = Fmu3::new(m);
    f.init();
    let first = f.outputs();
    let run = |f: &mut Fmu3| {
        f.init();
        f.set_f64(&rest_vrs(m), &input_at(m, 2, false));
        f.do_step(1e-3);
        f.outputs()
    };
    f.reset();
    let reference = run(&mut f);
    let mut rss_after_warmup = 0;
    for k in 0..10_000 {
        assert_eq!(f.reset(), 0);
        if k % 1000 == 0 {
            assert_eq!(run(&mut f), reference);
            f.reset();
        }
        f.init();
        if k == 500 {
            rss_after_warmup = rss();
        }
    }
    f.reset();
    f.init();
    assert_eq!(f.outputs(), first);
    let growth = rss().saturating_sub(rss_after_warmup);
    assert!(growth < 1 << 20, "RSS grew by {growth} bytes over 10 000 resets");
}

#[test]
fn instantiate_free_cycles_keep_memory_flat() {
    let mut base = 0;
    for k in 0..1000 {
        let m = ModelId::ALL[k % 2];
        let mut f = Fmu3::new(m);
        f.init();
        f.do_step(1e-3);
        let s = f.get_state();
        f.free_state(s);
        drop(f);
        if k == 100 {
            base = rss();
        }
    }
    let growth = rss().saturating_sub(base);
    assert!(
        growth < 1 << 20,
        "RSS grew by {growth} bytes over 900 instantiate/free cycles"
    );
}

#[test]
fn two_instances_in_two_threads_evolve_independently() {
    let m = ModelId::Spine2D;
    let trajectory = move |scale: f64| {
        let mut f = Fmu3::new(m);
        f.init();
        let mut out = Vec::new();
        for k in 0..300 {
            let u: Vec<f64> = input_at(m, k, false).iter().map(|r| r * scale).collect();
            f.set_f64(&rest_vrs(m), &u);
            assert_eq!(f.do_step(1e-3), 0);
            out.extend(f.outputs());
        }
        out
    };
    let (a_seq, b_seq) = (trajectory(1.0), trajectory(0.98));
    let ta = std::thread::spawn(move || trajectory(1.0));
    let tb = std::thread::spawn(move || trajectory(0.98));
    let (a, b) = (ta.join().unwrap(), tb.join().unwrap());
    assert_eq!(a, a_seq);
    assert_eq!(b, b_seq);
    assert_ne!(a, b);
}

/// Directional (and adjoint) derivatives agree with central differences of the outputs,
/// computed through the FMU's own interface (inputs, and initial_state in initialization mode).
#[test]
fn directional_derivatives_match_central_differences() {
    for m in ModelId::ALL {
        let (ns, nc) = (m.n_states(), m.n_cables());
        let mut f = Fmu3::new(m);
        assert_eq!(f.enter_init(), 0);
        // A generic point: displaced pose, moving, stretched cables.
        let mut x0 = m.start_state();
        for (i, x) in x0.iter_mut().enumerate() {
            *x += 1e-3 * ultraspine_core::math::sin((i as f64) * 0.7);
        }
        let init_vrs: Vec<u32> = (0..ns).map(|i| VariableId::InitialState(i).vr()).collect();
        assert_eq!(f.set_f64(&init_vrs, &x0), 0, "{:?}", f.messages());
        let u0: Vec<f64> = m.start_rest_lengths().iter().map(|r| r * 0.97).collect();
        assert_eq!(f.set_f64(&rest_vrs(m), &u0), 0);
        let mut unknowns = output_vrs(m);
        unknowns.extend((0..ns).map(|i| VariableId::Derivative(i).vr()));
        let mut knowns: Vec<u32> = (0..ns).map(|i| VariableId::State(i).vr()).collect();
        knowns.extend(rest_vrs(m));
        let eps = 1e-7;
        let mut jac = vec![vec![0.0; knowns.len()]; unknowns.len()];
        for (c, &k) in knowns.iter().enumerate() {
            let mut seed = vec![0.0; knowns.len()];
            seed[c] = 1.0;
            let dd = f.directional(&unknowns, &knowns, &seed);
            // Central difference through the interface.
            let (set_vr, base) = if c < ns {
                (VariableId::InitialState(c).vr(), x0[c])
            } else {
                (k, u0[c - ns])
            };
            f.set_f64(&[set_vr], &[base + eps]);
            let plus = f.get_f64(&unknowns);
            f.set_f64(&[set_vr], &[base - eps]);
            let minus = f.get_f64(&unknowns);
            f.set_f64(&[set_vr], &[base]);
            for r in 0..unknowns.len() {
                let fd = (plus[r] - minus[r]) / (2.0 * eps);
                let tol = 1e-5 * (1.0 + dd[r].abs().max(fd.abs()));
                assert!(
                    (fd - dd[r]).abs() < tol,
                    "{m:?} d(vr {})/d(vr {k}): exact {} vs central difference {fd}",
                    unknowns[r],
                    dd[r]
                );
                jac[r][c] = dd[r];
            }
        }
        // Adjoint: Jᵀ w for a random-ish w.
        let w: Vec<f64> = (0..unknowns.len())
            .map(|r| ultraspine_core::math::cos((r as f64) * 1.3))
            .collect();
        let adj = f.adjoint(&unknowns, &knowns, &w);
        for c in 0..knowns.len() {
            let expect: f64 = (0..unknowns.len()).map(|r| jac[r][c] * w[r]).sum();
            assert!(
                (adj[c] - expect).abs() < 1e-9 * (1.0 + expect.abs()),
                "adjoint column {c}"
            );
        }
        // der(state) rows equal the core's exact continuous Jacobian.
        let model = ultraspine_core::SpineModel::new(m.physical_params()).unwrap();
        let lin = model.continuous_jacobian(&x0, &u0);
        for i in 0..ns {
            for c in 0..ns + nc {
                let exact = if c < ns { lin.a[(i, c)] } else { lin.b[(i, c - ns)] };
                let r = output_vrs(m).len() + i;
                assert!((jac[r][c] - exact).abs() <= 1e-12 * (1.0 + exact.abs()), "A/B[{i},{c}]");
            }
        }
    }
}

#[test]
fn bad_values_are_refused_with_a_message_and_the_state_unchanged() {
    let m = ModelId::Spine2D;
    let mut f = Fmu3::new(m);
    f.init();
    f.do_step(1e-3);
    let before = f.outputs();
    let rest = rest_vrs(m);
    let good = m.start_rest_lengths();
    for (value, text) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (0.0, "must be > 0"),
        (-0.05, "-0.05"),
    ] {
        let mut u = good.clone();
        u[1] = value;
        assert_eq!(f.set_f64(&rest, &u), 3);
        let msg = f.last_message();
        assert!(msg.contains("rest_length[2]") && msg.contains(text), "{msg}");
        assert_eq!(f.outputs(), before);
        assert_eq!(f.get_f64(&rest), good, "no partial write");
    }
    // Tunable parameter in step mode.
    assert_eq!(f.set_f64(&[VariableId::Stiffness.vr()], &[f64::NAN]), 3);
    assert!(f.last_message().contains("stiffness"), "{}", f.last_message());
    assert_eq!(f.set_f64(&[VariableId::Damping.vr()], &[-1.0]), 3);
    assert!(f.last_message().contains("damping") && f.last_message().contains("-1"));
    // Fixed parameter in step mode.
    assert_eq!(f.set_f64(&[VariableId::Gravity.vr()], &[9.0]), 3);
    assert!(f.last_message().contains("gravity"), "{}", f.last_message());
    // Outputs and unknown value references.
    assert_eq!(f.set_f64(&[VariableId::State(0).vr()], &[0.0]), 3);
    assert!(f.last_message().contains("state[1]"));
    assert_eq!(f.set_f64(&[999_999], &[0.0]), 3);
    assert!(f.last_message().contains("999999"));
    let mut v = [0.0];
    assert_eq!(
        // SAFETY: valid pointers.
        unsafe { fmi3GetFloat64(f.handle, [77_777u32].as_ptr(), 1, v.as_mut_ptr(), 1) },
        3
    );
    assert!(f.last_message().contains("unknown value reference 77777"));
    assert_eq!(f.outputs(), before);
    // Tuning a tunable parameter keeps the state and changes the tensions.
    assert_eq!(f.set_f64(&[VariableId::Stiffness.vr()], &[2500.0]), 0);
    assert_eq!(f.outputs()[..6], before[..6]);
    // Parameters in initialization mode: bad values and codes.
    let mut g = Fmu3::new(m);
    g.enter_init();
    assert_eq!(g.set_i32(&[VariableId::Variant.vr()], &[7]), 3);
    assert!(g.last_message().contains("variant = 7"), "{}", g.last_message());
    assert_eq!(g.set_i32(&[VariableId::Integrator.vr()], &[-2]), 3);
    assert!(g.last_message().contains("integrator = -2"));
    assert_eq!(g.set_f64(&[VariableId::InternalStep.vr()], &[0.0]), 3);
    assert!(g.last_message().contains("internal_step"), "{}", g.last_message());
    assert_eq!(g.set_f64(&[VariableId::InitialState(2).vr()], &[f64::NAN]), 3);
    assert!(g.last_message().contains("initial_state[3]"), "{}", g.last_message());
    // The legacy variant accepts a negative rest length.
    assert_eq!(g.set_i32(&[VariableId::Variant.vr()], &[1]), 0);
    assert_eq!(g.set_f64(&[rest[0]], &[-0.05]), 0);
    assert_eq!(g.exit_init(), 0);
    assert_eq!(g.do_step(1e-5), 0, "{:?}", g.messages());
}

#[test]
fn the_euler_singularity_is_an_error_naming_the_variable() {
    let m = ModelId::Spine3D;
    let mut f = Fmu3::new(m);
    f.enter_init();
    assert_eq!(
        f.set_f64(&[VariableId::InitialState(16).vr()], &[std::f64::consts::FRAC_PI_2]),
        3
    );
    assert!(f.last_message().contains("initial_state[17]"), "{}", f.last_message());
}

#[test]
fn illegal_calls_and_null_pointers_are_errors() {
    let m = ModelId::Spine2D;
    let (none, msgs) = Fmu3::try_new(m, "{wrong}");
    assert!(none.is_none());
    assert!(
        msgs.iter().any(|s| s.contains("wrong") && s.contains("{wrong}")),
        "{msgs:?}"
    );
    let (none, msgs) = Fmu3::try_new(m, "");
    assert!(none.is_none() && msgs.iter().any(|s| s.contains("missing")), "{msgs:?}");
    let mut f = Fmu3::new(m);
    // doStep before initialization.
    assert_eq!(f.do_step(1e-3), 3);
    assert!(
        f.last_message().contains("illegal call sequence"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.exit_init(), 3);
    f.init();
    assert_eq!(f.enter_init(), 3);
    // n = 0 with null arrays is OK; n > 0 with null is an error.
    // SAFETY: null with n = 0 is allowed by the API.
    unsafe {
        assert_eq!(
            fmi3GetFloat64(f.handle, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            0
        );
        assert_eq!(fmi3SetFloat64(f.handle, std::ptr::null(), 0, std::ptr::null(), 0), 0);
        assert_eq!(fmi3GetInt64(f.handle, std::ptr::null(), 0, std::ptr::null_mut(), 0), 0);
        assert_eq!(
            fmi3GetFloat64(f.handle, std::ptr::null(), 2, std::ptr::null_mut(), 2),
            3
        );
        assert_eq!(fmi3GetFloat64(f.handle, [0u32].as_ptr(), 1, std::ptr::null_mut(), 2), 3);
        assert!(f.last_message().contains("nValues"));
        assert_eq!(
            fmi3GetFloat64(std::ptr::null_mut(), std::ptr::null(), 0, std::ptr::null_mut(), 0),
            3
        );
        assert_eq!(fmi3SetFMUState(f.handle, std::ptr::null_mut()), 3);
        assert_eq!(fmi3EnterEventMode(f.handle), 3);
        assert!(
            f.last_message().contains("Co-Simulation instance"),
            "{}",
            f.last_message()
        );
        assert_eq!(fmi3EnterConfigurationMode(f.handle), 3);
        assert!(f.last_message().contains("not supported"));
        assert_eq!(fmi3GetNumberOfContinuousStates(f.handle, std::ptr::null_mut()), 3);
        assert_eq!(
            fmi3DoStep(
                f.handle,
                0.0,
                1e-3,
                false,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut()
            ),
            3
        );
        assert!(f.last_message().contains("NULL"));
        fmi3FreeInstance(std::ptr::null_mut());
    }
    assert_eq!(f.do_step(-1.0), 3);
    assert!(f.last_message().contains("communicationStepSize = -1"));
    assert_eq!(f.do_step(1e-3), 0);
}

#[test]
fn fmi2_api_runs_and_checks_the_guid() {
    use std::ffi::CString;
    let functions = fmi2::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("x").unwrap();
    for m in ModelId::ALL {
        let guid = CString::new(m.token()).unwrap();
        // SAFETY: valid arguments.
        unsafe {
            let bad = CString::new("{bad}").unwrap();
            assert!(
                fmi2::fmi2Instantiate(name.as_ptr(), 1, bad.as_ptr(), std::ptr::null(), &functions, 0, 0).is_null()
            );
            assert!(
                fmi2::fmi2Instantiate(name.as_ptr(), 5, guid.as_ptr(), std::ptr::null(), &functions, 0, 0).is_null()
            );
            let me = fmi2::fmi2Instantiate(name.as_ptr(), 0, guid.as_ptr(), std::ptr::null(), &functions, 0, 0);
            assert!(!me.is_null());
            assert_eq!(fmi2::fmi2SetupExperiment(me, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2::fmi2EnterInitializationMode(me), 0);
            assert_eq!(fmi2::fmi2ExitInitializationMode(me), 0);
            assert_eq!(
                fmi2::fmi2DoStep(me, 0.0, 1e-3, 1),
                3,
                "no doStep on a Model Exchange instance"
            );
            let mut info = fmi2::fmi2EventInfo {
                newDiscreteStatesNeeded: 1,
                terminateSimulation: 1,
                nominalsOfContinuousStatesChanged: 1,
                valuesOfContinuousStatesChanged: 1,
                nextEventTimeDefined: 1,
                nextEventTime: 1.0,
            };
            assert_eq!(fmi2::fmi2NewDiscreteStates(me, &mut info), 0);
            assert_eq!((info.newDiscreteStatesNeeded, info.nextEventTimeDefined), (0, 0));
            assert_eq!(fmi2::fmi2EnterContinuousTimeMode(me), 0);
            let ns = m.n_states();
            let mut x = vec![0.0; ns];
            let mut dx = vec![0.0; ns];
            assert_eq!(fmi2::fmi2GetContinuousStates(me, x.as_mut_ptr(), ns), 0);
            assert_eq!(x, m.start_state());
            assert_eq!(fmi2::fmi2GetDerivatives(me, dx.as_mut_ptr(), ns), 0);
            assert_eq!(fmi2::fmi2GetDerivatives(me, dx.as_mut_ptr(), ns + 1), 3);
            assert_eq!(fmi2::fmi2GetEventIndicators(me, std::ptr::null_mut(), 0), 0);
            assert_eq!(fmi2::fmi2SetTime(me, 0.5), 0);
            assert_eq!(fmi2::fmi2SetContinuousStates(me, x.as_ptr(), ns), 0);
            let (mut ev, mut term) = (1, 1);
            assert_eq!(fmi2::fmi2CompletedIntegratorStep(me, 1, &mut ev, &mut term), 0);
            assert_eq!((ev, term), (0, 0));
            fmi2::fmi2FreeInstance(me);
            let c = fmi2::fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &functions, 0, 0);
            assert!(!c.is_null());
            assert_eq!(fmi2::fmi2DoStep(c, 0.0, 1e-3, 1), 3);
            assert_eq!(fmi2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
            assert_eq!(fmi2::fmi2EnterInitializationMode(c), 0);
            assert_eq!(fmi2::fmi2ExitInitializationMode(c), 0);
            let mut s: fmi2::fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(fmi2::fmi2GetFMUstate(c, &mut s), 0);
            assert_eq!(fmi2::fmi2DoStep(c, 0.0, 1e-3, 1), 0);
            let vr = [VariableId::State(1).vr()];
            let mut a = [0.0];
            assert_eq!(fmi2::fmi2GetReal(c, vr.as_ptr(), 1, a.as_mut_ptr()), 0);
            assert_eq!(fmi2::fmi2SetFMUstate(c, s), 0);
            assert_eq!(fmi2::fmi2DoStep(c, 0.0, 1e-3, 1), 0);
            let mut b = [0.0];
            assert_eq!(fmi2::fmi2GetReal(c, vr.as_ptr(), 1, b.as_mut_ptr()), 0);
            assert_eq!(a, b);
            let mut n = 0;
            assert_eq!(fmi2::fmi2SerializedFMUstateSize(c, s, &mut n), 0);
            let mut bytes = vec![0 as std::ffi::c_char; n];
            assert_eq!(fmi2::fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), n), 0);
            assert_eq!(fmi2::fmi2DeSerializeFMUstate(c, bytes.as_ptr(), n, &mut s), 0);
            assert_eq!(fmi2::fmi2FreeFMUstate(c, &mut s), 0);
            assert!(s.is_null());
            assert_eq!(fmi2::fmi2Reset(c), 0);
            assert_eq!(fmi2::fmi2Terminate(c), 3);
            fmi2::fmi2FreeInstance(c);
        }
    }
}

/// Model Exchange: an importer's forward Euler over the FMU's derivatives reproduces the
/// core's Euler integrator bit for bit (FMI 3, both models).
#[test]
fn model_exchange_with_an_importer_euler_equals_the_core() {
    use std::ffi::{CString, c_void};
    for m in ModelId::ALL {
        let mut params = m.physical_params();
        params.integrator = ultraspine_core::Integrator::Euler;
        let h = params.internal_step;
        let mut spine = Spine::new(params).unwrap();
        let name = CString::new("me").unwrap();
        let token = CString::new(m.token()).unwrap();
        let ns = m.n_states();
        // SAFETY: valid arguments; the instance is freed at the end.
        unsafe {
            let inst = fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                std::ptr::null_mut::<c_void>(),
                None,
            );
            assert!(!inst.is_null());
            let mut n = 0;
            assert_eq!(fmi3GetNumberOfContinuousStates(inst, &mut n), 0);
            assert_eq!(n, ns);
            assert_eq!(fmi3EnterInitializationMode(inst, false, 0.0, 0.0, false, 0.0), 0);
            assert_eq!(fmi3ExitInitializationMode(inst), 0);
            let mut flags = [true; 5];
            let mut next = 1.0;
            let [a, b, c, d, e] = &mut flags;
            assert_eq!(fmi3UpdateDiscreteStates(inst, a, b, c, d, e, &mut next), 0);
            assert_eq!(flags, [false; 5]);
            assert_eq!(fmi3EnterContinuousTimeMode(inst), 0);
            let rest = rest_vrs(m);
            let mut x = vec![0.0; ns];
            let mut dx = vec![0.0; ns];
            for k in 0..50 {
                let u = input_at(m, k, false);
                assert_eq!(fmi3SetFloat64(inst, rest.as_ptr(), rest.len(), u.as_ptr(), u.len()), 0);
                assert_eq!(fmi3GetContinuousStates(inst, x.as_mut_ptr(), ns), 0);
                assert_eq!(fmi3GetContinuousStateDerivatives(inst, dx.as_mut_ptr(), ns), 0);
                for i in 0..ns {
                    x[i] += dx[i] * h;
                }
                assert_eq!(fmi3SetTime(inst, (k + 1) as f64 * h), 0);
                assert_eq!(fmi3SetContinuousStates(inst, x.as_ptr(), ns), 0);
                let (mut ev, mut term) = (true, true);
                assert_eq!(fmi3CompletedIntegratorStep(inst, true, &mut ev, &mut term), 0);
                assert!(!ev && !term);
                spine.advance(&u, 1).unwrap();
                assert_eq!(x, spine.state(), "{m:?} step {k}");
            }
            // A bad state is refused and leaves the state as it was.
            let mut bad = x.clone();
            bad[0] = f64::NAN;
            assert_eq!(fmi3SetContinuousStates(inst, bad.as_ptr(), ns), 3);
            assert_eq!(fmi3SetContinuousStates(inst, x.as_ptr(), ns - 1), 3);
            let mut y = vec![0.0; ns];
            assert_eq!(fmi3GetContinuousStates(inst, y.as_mut_ptr(), ns), 0);
            assert_eq!(x, y);
            let (mut t, mut early, mut ev2, mut term2) = (0.0, false, false, false);
            assert_eq!(
                fmi3DoStep(inst, 0.0, h, false, &mut ev2, &mut term2, &mut early, &mut t),
                3
            );
            assert_eq!(fmi3EnterEventMode(inst), 0);
            assert_eq!(fmi3Terminate(inst), 0);
            fmi3FreeInstance(inst);
        }
    }
}

//! Seeded random FMI call sequences (issue 14): any order of the C API's functions, with
//! valid, extreme and invalid arguments (NaN/inf/huge values, unknown value references, NULL
//! arrays, wrong counts, freed FMU states, corrupted serialized states), in Co-Simulation and
//! Model Exchange, FMI 2 and FMI 3. Invariants after every call:
//!
//! * the process does not crash and no call returns Fatal (that would be a caught panic);
//! * FMI 3: every non-OK status comes with a logged message, and every message names its
//!   function (`fmi3…:`); FMI 2 is driven without a logger (a variadic logger cannot be written
//!   in stable Rust; the FMI 2 messages are checked through fmpy in `fmu/tests/python`);
//! * a value read with OK is finite.
//!
//! Each batch of sequences runs in a child process (this test binary re-run with
//! `ULTRASPINE_FUZZ_CHILD`), so a crash (a signal, an abort) is caught by the parent and reported
//! with the seed of the sequence that was running. The normal run does
//! `ULTRASPINE_FUZZ_SEQUENCES` = 2 000 sequences per FMI version; a longer run:
//!
//! ```sh
//! ULTRASPINE_FUZZ_SEQUENCES=200000 ULTRASPINE_FUZZ_SEED=7 cargo test -p ultraspine-fmu --test fuzz_call_sequences
//! ```

mod common;

use std::ffi::{CString, c_void};
use std::io::Write;
use std::process::Command;

use common::{Log, log_cb};
use ultraspine_fmu::fmi2;
use ultraspine_fmu::fmi3::*;
use ultraspine_fmu::vars::{ModelId, VariableId, variables};

const CHILD_ENV: &str = "ULTRASPINE_FUZZ_CHILD";
const COUNT_ENV: &str = "ULTRASPINE_FUZZ_SEQUENCES";
const SEED_ENV: &str = "ULTRASPINE_FUZZ_SEED";
const BATCH: u64 = 500;

/// splitmix64: small, seedable, good enough to pick calls and arguments.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn chance(&mut self, p: f64) -> bool {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64 <= p
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
}

/// A value for a Real variable: mostly near its start value, sometimes extreme or invalid.
fn real_value(r: &mut Rng, start: f64) -> f64 {
    match r.below(12) {
        0 => f64::NAN,
        1 => r.pick(&[f64::INFINITY, f64::NEG_INFINITY]),
        2 => 0.0,
        3 => -1.0,
        4 => r.pick(&[1e307, -1e307, 1e-12, 1e-300]),
        _ => start * r.pick(&[0.5, 0.9, 1.0, 1.0, 1.02, 1.5]),
    }
}

fn step_size(r: &mut Rng, h: f64) -> f64 {
    match r.below(10) {
        0 => f64::NAN,
        1 => r.pick(&[0.0, -1.0, 1e9, 1e-15]),
        2 => 2.4 * h,
        3 => 0.01,
        _ => h * (1 + r.below(20)) as f64 * r.pick(&[1.0, 1.0, 1.0, 10.0]),
    }
}

struct Pools {
    reals: Vec<(u32, f64)>,
    ints: Vec<(u32, i32)>,
    knowns: Vec<u32>,
    unknowns: Vec<u32>,
    ns: usize,
}

fn pools(m: ModelId) -> Pools {
    let mut reals = Vec::new();
    let mut ints = Vec::new();
    for v in variables(m) {
        match (v.ty, v.start) {
            (ultraspine_fmu::vars::VarType::Real, ultraspine_fmu::vars::Start::Real(s)) => reals.push((v.vr, s)),
            (ultraspine_fmu::vars::VarType::Real, _) => reals.push((v.vr, 1.0)),
            (ultraspine_fmu::vars::VarType::Integer, ultraspine_fmu::vars::Start::Integer(s)) => ints.push((v.vr, s)),
            _ => {}
        }
    }
    reals.push((77_777, 1.0)); // unknown value references
    ints.push((999, 1));
    let (ns, nc) = (m.n_states(), m.n_cables());
    let mut knowns: Vec<u32> = (0..ns).map(|i| VariableId::State(i).vr()).collect();
    knowns.extend((0..nc).map(|j| VariableId::RestLength(j).vr()));
    knowns.push(VariableId::Stiffness.vr()); // not a known: refused
    let mut unknowns: Vec<u32> = (0..ns).map(|i| VariableId::Derivative(i).vr()).collect();
    unknowns.extend((0..nc).map(|j| VariableId::Tension(j).vr()));
    unknowns.push(VariableId::Time.vr()); // not an unknown: refused
    Pools {
        reals,
        ints,
        knowns,
        unknowns,
        ns,
    }
}

fn pick_vrs<T: Copy>(r: &mut Rng, pool: &[(u32, T)]) -> (Vec<u32>, Vec<T>) {
    let n = r.below(4);
    (0..n).map(|_| r.pick(pool)).unzip()
}

/// Calls made and communication steps that succeeded (to show the sequences get deep).
#[derive(Default)]
struct Tally {
    calls: u64,
    steps_ok: u64,
    non_ok: u64,
}

/// One FMI 3 sequence; panics (failing the child) on a broken invariant.
fn fmi3_sequence(seed: u64, tally: &mut Tally) {
    let mut r = Rng(seed);
    let m = r.pick(&ModelId::ALL);
    let me = r.chance(0.25);
    let p = pools(m);
    let h = m.physical_params().internal_step;
    let log: Box<Log> = Box::default();
    let env = &*log as *const Log as *mut c_void;
    let name = CString::new("fuzz").unwrap();
    let token = CString::new(if r.chance(0.03) { "{nope}" } else { m.token() }).unwrap();
    let logging = r.chance(0.5);
    // SAFETY: valid strings; the log outlives the instance.
    let c = unsafe {
        if me {
            fmi3InstantiateModelExchange(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                logging,
                env,
                Some(log_cb),
            )
        } else {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                logging,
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
    if c.is_null() {
        let msgs = log.lock().unwrap();
        assert!(
            msgs.iter().any(|(_, s)| s.contains("instantiation token")),
            "seed {seed}: NULL without a message: {msgs:?}"
        );
        return;
    }
    let mut held: Vec<fmi3FMUState> = Vec::new();
    let mut freed: Vec<fmi3FMUState> = Vec::new();
    let mut t = 0.0;
    // Most sequences start like a real importer, so that the random part runs in step mode.
    if r.chance(0.7) {
        // SAFETY: live handle.
        unsafe {
            assert_eq!(
                fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                0,
                "seed {seed}"
            );
            assert_eq!(fmi3ExitInitializationMode(c), 0, "seed {seed}");
            if me {
                assert_eq!(fmi3EnterContinuousTimeMode(c), 0, "seed {seed}");
            }
        }
    }
    for call in 0..(10 + r.below(50)) {
        let before = log.lock().unwrap().len();
        let mut values_ok: Vec<f64> = Vec::new();
        // SAFETY: every pointer is valid for its count (or NULL with a count the FMU must refuse).
        let (what, status) = unsafe {
            match r.below(20) {
                0 => {
                    let start = r.pick(&[0.0, 0.0, 0.5, f64::NAN, f64::INFINITY]);
                    let stop_defined = r.chance(0.4);
                    let stop = r.pick(&[0.05, 1.0, -1.0, f64::NAN]);
                    let s = fmi3EnterInitializationMode(c, false, 0.0, start, stop_defined, stop);
                    if s == 0 {
                        t = start;
                    }
                    ("enterInitializationMode", s)
                }
                1 => ("exitInitializationMode", fmi3ExitInitializationMode(c)),
                2..=4 => {
                    // The master's time: its own, the FMU's (after a restore), or off the grid.
                    let mut now = [0.0];
                    if r.chance(0.5) && fmi3GetFloat64(c, [0u32].as_ptr(), 1, now.as_mut_ptr(), 1) == 0 {
                        t = now[0];
                    }
                    let point = if r.chance(0.05) { t + 0.3 } else { t };
                    let dt = step_size(&mut r, h);
                    let (mut a, mut b, mut e, mut last) = (false, false, false, 0.0);
                    let s = fmi3DoStep(c, point, dt, false, &mut a, &mut b, &mut e, &mut last);
                    if s == 0 {
                        t = point + dt;
                    }
                    ("doStep", s)
                }
                5 | 6 => {
                    let (vrs, starts) = pick_vrs(&mut r, &p.reals);
                    let vals: Vec<f64> = starts.iter().map(|&s| real_value(&mut r, s)).collect();
                    let nv = if r.chance(0.05) { vals.len() + 1 } else { vals.len() };
                    (
                        "setFloat64",
                        // A wrong nValues is refused before the values are read.
                        fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), nv),
                    )
                }
                7 | 8 => {
                    let (vrs, _) = pick_vrs(&mut r, &p.reals);
                    let mut out = vec![0.0; vrs.len()];
                    let s = if r.chance(0.05) && !vrs.is_empty() {
                        fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), std::ptr::null_mut(), vrs.len())
                    } else {
                        fmi3GetFloat64(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
                    };
                    values_ok = out;
                    ("getFloat64", s)
                }
                9 => {
                    let (vrs, starts) = pick_vrs(&mut r, &p.ints);
                    let vals: Vec<i32> = starts
                        .iter()
                        .map(|&s| r.pick(&[s, s, 0, 1, 2, -1, 7, 100, i32::MAX]))
                        .collect();
                    (
                        "setInt32",
                        fmi3SetInt32(c, vrs.as_ptr(), vrs.len(), vals.as_ptr(), vals.len()),
                    )
                }
                10 => {
                    let mut s: fmi3FMUState = if r.chance(0.3) && !held.is_empty() {
                        r.pick(&held)
                    } else {
                        std::ptr::null_mut()
                    };
                    let was_null = s.is_null();
                    let st = fmi3GetFMUState(c, &mut s);
                    if st == 0 && was_null {
                        held.push(s);
                    }
                    ("getFMUState", st)
                }
                11 => {
                    let s = if !freed.is_empty() && r.chance(0.2) {
                        r.pick(&freed)
                    } else if !held.is_empty() {
                        r.pick(&held)
                    } else {
                        std::ptr::null_mut()
                    };
                    ("setFMUState", fmi3SetFMUState(c, s))
                }
                12 => {
                    if held.is_empty() {
                        continue;
                    }
                    let k = r.below(held.len());
                    let mut s = held.swap_remove(k);
                    let keep = s;
                    let st = fmi3FreeFMUState(c, &mut s);
                    freed.push(keep);
                    ("freeFMUState", st)
                }
                13 => {
                    let Some(&s) = held.first() else { continue };
                    let mut n = 0usize;
                    let st = fmi3SerializedFMUStateSize(c, s, &mut n);
                    assert_eq!(st, 0, "seed {seed}: size of a held state");
                    let mut bytes = vec![0u8; n];
                    assert_eq!(fmi3SerializeFMUState(c, s, bytes.as_mut_ptr(), n), 0);
                    if r.chance(0.5) {
                        let i = r.below(n);
                        bytes[i] ^= 1 << r.below(8);
                    }
                    let cut = if r.chance(0.1) { r.below(n) } else { n };
                    let mut out: fmi3FMUState = std::ptr::null_mut();
                    let st = fmi3DeserializeFMUState(c, bytes.as_ptr(), cut, &mut out);
                    if st == 0 {
                        held.push(out);
                    }
                    ("deserializeFMUState", st)
                }
                14 => ("terminate", fmi3Terminate(c)),
                15 => {
                    t = 0.0;
                    ("reset", fmi3Reset(c))
                }
                16 => {
                    let nu = 1 + r.below(3);
                    let nk = 1 + r.below(3);
                    let u: Vec<u32> = (0..nu).map(|_| r.pick(&p.unknowns)).collect();
                    let k: Vec<u32> = (0..nk).map(|_| r.pick(&p.knowns)).collect();
                    let seed_v: Vec<f64> = (0..nk).map(|_| real_value(&mut r, 1.0)).collect();
                    let mut out = vec![0.0; nu];
                    let nseed = if r.chance(0.1) { nk + 1 } else { nk };
                    let st = if r.chance(0.5) {
                        fmi3GetDirectionalDerivative(
                            c,
                            u.as_ptr(),
                            nu,
                            k.as_ptr(),
                            nk,
                            seed_v.as_ptr(),
                            nseed, // a wrong count is refused before reading
                            out.as_mut_ptr(),
                            nu,
                        )
                    } else {
                        let seed_u: Vec<f64> = (0..nu).map(|_| 1.0).collect();
                        let mut out_k = vec![0.0; nk];
                        fmi3GetAdjointDerivative(
                            c,
                            u.as_ptr(),
                            nu,
                            k.as_ptr(),
                            nk,
                            seed_u.as_ptr(),
                            nu,
                            out_k.as_mut_ptr(),
                            nk,
                        )
                    };
                    ("directional/adjoint derivative", st)
                }
                17 => {
                    let x: Vec<f64> = m
                        .start_state()
                        .iter()
                        .map(|&v| if r.chance(0.2) { real_value(&mut r, v) } else { v })
                        .collect();
                    let n = if r.chance(0.1) { x.len() - 1 } else { x.len() };
                    match r.below(5) {
                        0 => ("enterEventMode", fmi3EnterEventMode(c)),
                        1 => ("enterContinuousTimeMode", fmi3EnterContinuousTimeMode(c)),
                        2 => ("setTime", fmi3SetTime(c, r.pick(&[0.0, 0.1, f64::NAN]))),
                        3 => ("setContinuousStates", fmi3SetContinuousStates(c, x.as_ptr(), n)),
                        _ => {
                            let mut dx = vec![0.0; p.ns];
                            let st = fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), p.ns);
                            values_ok = dx;
                            ("getContinuousStateDerivatives", st)
                        }
                    }
                }
                18 => {
                    let cats = [c"logEvents".as_ptr(), c"noSuchCategory".as_ptr()];
                    let n = r.below(3);
                    (
                        "setDebugLogging",
                        fmi3SetDebugLogging(c, r.chance(0.5), n, cats.as_ptr()),
                    )
                }
                _ => {
                    let (vrs, _) = pick_vrs(&mut r, &p.ints);
                    let mut out = vec![0i32; vrs.len()];
                    (
                        "getInt32",
                        fmi3GetInt32(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len()),
                    )
                }
            }
        };
        let msgs = log.lock().unwrap();
        let new = &msgs[before..];
        let ctx = || format!("seed {seed}, call {call} ({what}, {m:?}, ME = {me}): status {status}, messages {new:?}");
        assert!((0..=3).contains(&status), "{}", ctx());
        tally.calls += 1;
        tally.steps_ok += u64::from(what == "doStep" && status == 0);
        tally.non_ok += u64::from(status != 0);
        if status != 0 {
            assert!(!new.is_empty(), "a non-OK status without a message: {}", ctx());
        } else {
            assert!(
                values_ok.iter().all(|v| v.is_finite()),
                "OK with a non-finite value: {}",
                ctx()
            );
        }
        assert!(
            new.iter().all(|(_, s)| s.starts_with("fmi3")),
            "a message without its function: {}",
            ctx()
        );
    }
    // FreeInstance with states still held: freed with it.
    // SAFETY: live handle, freed once.
    unsafe { fmi3FreeInstance(c) };
}

/// One FMI 2 sequence (no logger: statuses and values only).
fn fmi2_sequence(seed: u64, tally: &mut Tally) {
    let mut r = Rng(seed);
    let m = r.pick(&ModelId::ALL);
    let p = pools(m);
    let h = m.physical_params().internal_step;
    let functions = fmi2::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let name = CString::new("fuzz").unwrap();
    let guid = CString::new(if r.chance(0.03) { "{nope}" } else { m.token() }).unwrap();
    let fmu_type = r.pick(&[1, 1, 1, 0]);
    // SAFETY: valid arguments.
    let c = unsafe {
        fmi2::fmi2Instantiate(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            std::ptr::null(),
            &functions,
            0,
            i32::from(r.chance(0.5)),
        )
    };
    if c.is_null() {
        return;
    }
    let mut held: Vec<fmi2::fmi2FMUstate> = Vec::new();
    let mut freed: Vec<fmi2::fmi2FMUstate> = Vec::new();
    let mut t = 0.0;
    if r.chance(0.7) {
        // SAFETY: live handle.
        unsafe {
            assert_eq!(fmi2::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0, "seed {seed}");
            assert_eq!(fmi2::fmi2EnterInitializationMode(c), 0, "seed {seed}");
            assert_eq!(fmi2::fmi2ExitInitializationMode(c), 0, "seed {seed}");
        }
    }
    for call in 0..(10 + r.below(50)) {
        let mut values_ok: Vec<f64> = Vec::new();
        // SAFETY: as in the FMI 3 sequence.
        let (what, status) = unsafe {
            match r.below(16) {
                0 => {
                    let start = r.pick(&[0.0, 0.0, 0.5, f64::NAN]);
                    let stop = r.pick(&[0.05, 1.0, -1.0, f64::NAN]);
                    let s = fmi2::fmi2SetupExperiment(c, 0, 0.0, start, i32::from(r.chance(0.4)), stop);
                    if s == 0 {
                        t = start;
                    }
                    ("setupExperiment", s)
                }
                1 => ("enterInitializationMode", fmi2::fmi2EnterInitializationMode(c)),
                2 => ("exitInitializationMode", fmi2::fmi2ExitInitializationMode(c)),
                3..=5 => {
                    let mut now = [0.0];
                    if r.chance(0.5) && fmi2::fmi2GetReal(c, [0u32].as_ptr(), 1, now.as_mut_ptr()) == 0 {
                        t = now[0];
                    }
                    let dt = step_size(&mut r, h);
                    let s = fmi2::fmi2DoStep(c, t, dt, 1);
                    if s == 0 {
                        t += dt;
                    }
                    ("doStep", s)
                }
                6 | 7 => {
                    let (vrs, starts) = pick_vrs(&mut r, &p.reals);
                    let vals: Vec<f64> = starts.iter().map(|&s| real_value(&mut r, s)).collect();
                    ("setReal", fmi2::fmi2SetReal(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()))
                }
                8 => {
                    let (vrs, _) = pick_vrs(&mut r, &p.reals);
                    let mut out = vec![0.0; vrs.len()];
                    let s = fmi2::fmi2GetReal(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
                    values_ok = out;
                    ("getReal", s)
                }
                9 => {
                    let (vrs, starts) = pick_vrs(&mut r, &p.ints);
                    let vals: Vec<i32> = starts.iter().map(|&s| r.pick(&[s, 0, 1, -1, 100])).collect();
                    (
                        "setInteger",
                        fmi2::fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), vals.as_ptr()),
                    )
                }
                10 => {
                    let mut s: fmi2::fmi2FMUstate = std::ptr::null_mut();
                    let st = fmi2::fmi2GetFMUstate(c, &mut s);
                    if st == 0 {
                        held.push(s);
                    }
                    ("getFMUstate", st)
                }
                11 => {
                    let s = if !freed.is_empty() && r.chance(0.2) {
                        r.pick(&freed)
                    } else if !held.is_empty() {
                        r.pick(&held)
                    } else {
                        std::ptr::null_mut()
                    };
                    ("setFMUstate", fmi2::fmi2SetFMUstate(c, s))
                }
                12 => {
                    if held.is_empty() {
                        continue;
                    }
                    let mut s = held.swap_remove(r.below(held.len()));
                    freed.push(s);
                    ("freeFMUstate", fmi2::fmi2FreeFMUstate(c, &mut s))
                }
                13 => {
                    let Some(&s) = held.first() else { continue };
                    let mut n = 0usize;
                    assert_eq!(fmi2::fmi2SerializedFMUstateSize(c, s, &mut n), 0, "seed {seed}");
                    let mut bytes = vec![0 as std::ffi::c_char; n];
                    assert_eq!(fmi2::fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), n), 0);
                    if r.chance(0.5) {
                        let i = r.below(n);
                        bytes[i] ^= 1 << r.below(7);
                    }
                    let mut out: fmi2::fmi2FMUstate = std::ptr::null_mut();
                    let st = fmi2::fmi2DeSerializeFMUstate(c, bytes.as_ptr(), n, &mut out);
                    if st == 0 {
                        held.push(out);
                    }
                    ("deSerializeFMUstate", st)
                }
                14 => {
                    let kind = r.pick(&[-1, 0, 1, 2, 3, 4]);
                    let mut v = 0;
                    let mut x = 0.0;
                    let st = match r.below(3) {
                        0 => fmi2::fmi2GetStatus(c, kind, &mut v),
                        1 => fmi2::fmi2GetRealStatus(c, kind, &mut x),
                        _ => fmi2::fmi2GetBooleanStatus(c, kind, &mut v),
                    };
                    ("get*Status", st)
                }
                _ => match r.below(3) {
                    0 => ("terminate", fmi2::fmi2Terminate(c)),
                    1 => {
                        t = 0.0;
                        ("reset", fmi2::fmi2Reset(c))
                    }
                    _ => {
                        let mut dx = vec![0.0; p.ns];
                        let st = fmi2::fmi2GetDerivatives(c, dx.as_mut_ptr(), p.ns);
                        values_ok = dx;
                        ("getDerivatives", st)
                    }
                },
            }
        };
        let ctx = || format!("seed {seed}, call {call} ({what}, {m:?}, fmuType {fmu_type}): status {status}");
        assert!((0..=3).contains(&status), "{}", ctx());
        tally.calls += 1;
        tally.steps_ok += u64::from(what == "doStep" && status == 0);
        tally.non_ok += u64::from(status != 0);
        if status == 0 {
            assert!(
                values_ok.iter().all(|v| v.is_finite()),
                "OK with a non-finite value: {}",
                ctx()
            );
        }
    }
    // SAFETY: live handle, freed once (with the states still held).
    unsafe { fmi2::fmi2FreeInstance(c) };
}

/// The child: run sequences `first..first + count` of one FMI version, announcing each seed
/// before it runs so that the parent can name the one a crash happened in.
#[test]
#[ignore = "the child process of random_fmi_call_sequences_never_crash_and_every_failure_is_logged"]
fn fuzz_child() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let parts: Vec<u64> = spec.split(':').map(|s| s.parse().unwrap()).collect();
    let (version, first, count) = (parts[0], parts[1], parts[2]);
    let mut out = std::io::stdout();
    let mut tally = Tally::default();
    for seed in first..first + count {
        writeln!(out, "SEED {seed}").unwrap();
        out.flush().unwrap();
        if version == 2 {
            fmi2_sequence(seed, &mut tally);
        } else {
            fmi3_sequence(seed, &mut tally);
        }
    }
    writeln!(out, "TALLY {} {} {}", tally.calls, tally.steps_ok, tally.non_ok).unwrap();
    writeln!(out, "BATCH-OK").unwrap();
}

#[test]
fn random_fmi_call_sequences_never_crash_and_every_failure_is_logged() {
    let count: u64 = std::env::var(COUNT_ENV)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let base: u64 = std::env::var(SEED_ENV).ok().and_then(|s| s.parse().ok()).unwrap_or(14);
    let exe = std::env::current_exe().unwrap();
    let started = std::time::Instant::now();
    let mut totals = [[0u64; 3]; 2];
    for version in [2u64, 3] {
        // Seeds are disjoint per version and reproducible: base * 10^9 + version * 10^8 + k.
        let first = base * 1_000_000_000 + version * 100_000_000;
        let mut k = 0;
        while k < count {
            let n = BATCH.min(count - k);
            let out = Command::new(&exe)
                .args(["fuzz_child", "--exact", "--ignored", "--nocapture", "--test-threads=1"])
                .env(CHILD_ENV, format!("{version}:{}:{n}", first + k))
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&out.stdout);
            if !(out.status.success() && stdout.contains("BATCH-OK")) {
                let last = stdout
                    .lines()
                    .rev()
                    .find(|l| l.starts_with("SEED "))
                    .unwrap_or("SEED ?");
                let stderr = String::from_utf8_lossy(&out.stderr);
                panic!(
                    "FMI {version}: the child died ({}) in {last} (rerun: {CHILD_ENV}={version}:{}:1 {} fuzz_child \
                     --exact --ignored --nocapture)\n{}",
                    out.status,
                    &last[5..],
                    exe.display(),
                    stderr.lines().rev().take(30).collect::<Vec<_>>().join("\n")
                );
            }
            let tally: Vec<u64> = stdout
                .lines()
                .find_map(|l| l.strip_prefix("TALLY "))
                .map(|l| l.split(' ').map(|v| v.parse().unwrap()).collect())
                .unwrap_or_default();
            for (total, v) in totals[version as usize - 2].iter_mut().zip(tally) {
                *total += v;
            }
            k += n;
        }
    }
    for (version, [calls, steps, non_ok]) in [(2, totals[0]), (3, totals[1])] {
        eprintln!(
            "FMI {version}: {count} sequences, {calls} calls, {steps} successful doSteps, {non_ok} non-OK statuses"
        );
        // A guard against a generator that never gets past initialization.
        assert!(
            2 * steps > count,
            "FMI {version}: the sequences rarely reach step mode ({steps} steps)"
        );
    }
    eprintln!("{:.1} s", started.elapsed().as_secs_f64());
}

//! A small in-process FMI 3 importer over the library's exported functions.

#![allow(dead_code)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::sync::Mutex;

use ultraspine_fmu::fmi3::*;
use ultraspine_fmu::vars::{ModelId, VariableId};

/// Messages logged by an instance.
pub type Log = Mutex<Vec<(i32, String)>>;

pub unsafe extern "C" fn log_cb(env: *mut c_void, status: i32, _category: *const c_char, message: *const c_char) {
    // SAFETY: env is the Box<Log> of the harness; message is NUL-terminated.
    let log = unsafe { &*(env as *const Log) };
    // SAFETY: the FMU passes a NUL-terminated message that lives for the call.
    let msg = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
    log.lock().unwrap().push((status, msg));
}

/// An FMI 3 co-simulation instance.
pub struct Fmu3 {
    pub model: ModelId,
    pub handle: fmi3Instance,
    pub log: Box<Log>,
    pub t: f64,
}

impl Fmu3 {
    pub fn try_new(model: ModelId, token: &str) -> (Option<Fmu3>, Vec<String>) {
        let log: Box<Log> = Box::new(Mutex::new(Vec::new()));
        let name = CString::new("test").unwrap();
        let tok = CString::new(token).unwrap();
        // SAFETY: valid strings and callback.
        let h = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                tok.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                std::ptr::null(),
                0,
                &*log as *const Log as *mut c_void,
                Some(log_cb),
                std::ptr::null(),
            )
        };
        let msgs = log.lock().unwrap().iter().map(|m| m.1.clone()).collect();
        if h.is_null() {
            (None, msgs)
        } else {
            (
                Some(Fmu3 {
                    model,
                    handle: h,
                    log,
                    t: 0.0,
                }),
                msgs,
            )
        }
    }

    pub fn new(model: ModelId) -> Fmu3 {
        Self::try_new(model, model.token()).0.expect("instantiate")
    }

    pub fn enter_init(&mut self) -> i32 {
        // SAFETY: live handle.
        unsafe { fmi3EnterInitializationMode(self.handle, false, 0.0, 0.0, false, 0.0) }
    }
    pub fn exit_init(&mut self) -> i32 {
        // SAFETY: live handle.
        unsafe { fmi3ExitInitializationMode(self.handle) }
    }
    pub fn init(&mut self) {
        assert_eq!(self.enter_init(), 0);
        assert_eq!(self.exit_init(), 0, "{:?}", self.messages());
    }
    pub fn set_f64(&mut self, vrs: &[u32], v: &[f64]) -> i32 {
        // SAFETY: matching lengths.
        unsafe { fmi3SetFloat64(self.handle, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    pub fn get_f64(&mut self, vrs: &[u32]) -> Vec<f64> {
        let mut v = vec![0.0; vrs.len()];
        // SAFETY: matching lengths.
        let s = unsafe { fmi3GetFloat64(self.handle, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        assert_eq!(s, 0, "{:?}", self.messages());
        v
    }
    pub fn set_i32(&mut self, vrs: &[u32], v: &[i32]) -> i32 {
        // SAFETY: matching lengths.
        unsafe { fmi3SetInt32(self.handle, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    pub fn do_step(&mut self, dt: f64) -> i32 {
        let (mut a, mut b, mut c, mut last) = (false, false, false, 0.0);
        // SAFETY: live handle, valid out pointers.
        let s = unsafe { fmi3DoStep(self.handle, self.t, dt, false, &mut a, &mut b, &mut c, &mut last) };
        if s == 0 {
            self.t += dt;
        }
        s
    }
    pub fn reset(&mut self) -> i32 {
        self.t = 0.0;
        // SAFETY: live handle.
        unsafe { fmi3Reset(self.handle) }
    }
    pub fn get_state(&mut self) -> fmi3FMUState {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: live handle.
        assert_eq!(unsafe { fmi3GetFMUState(self.handle, &mut s) }, 0);
        s
    }
    pub fn set_state(&mut self, s: fmi3FMUState) -> i32 {
        // SAFETY: a state of this library.
        unsafe { fmi3SetFMUState(self.handle, s) }
    }
    pub fn free_state(&mut self, mut s: fmi3FMUState) {
        // SAFETY: a state of this library.
        assert_eq!(unsafe { fmi3FreeFMUState(self.handle, &mut s) }, 0);
        assert!(s.is_null());
    }
    pub fn serialize(&mut self, s: fmi3FMUState) -> Vec<u8> {
        let mut n = 0usize;
        // SAFETY: a state of this library.
        assert_eq!(unsafe { fmi3SerializedFMUStateSize(self.handle, s, &mut n) }, 0);
        let mut b = vec![0u8; n];
        // SAFETY: n writable bytes.
        assert_eq!(unsafe { fmi3SerializeFMUState(self.handle, s, b.as_mut_ptr(), n) }, 0);
        b
    }
    pub fn deserialize(&mut self, b: &[u8]) -> Result<fmi3FMUState, i32> {
        let mut s: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: b.len() readable bytes.
        let st = unsafe { fmi3DeserializeFMUState(self.handle, b.as_ptr(), b.len(), &mut s) };
        if st == 0 { Ok(s) } else { Err(st) }
    }
    pub fn directional(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; unknowns.len()];
        // SAFETY: matching lengths.
        let s = unsafe {
            fmi3GetDirectionalDerivative(
                self.handle,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, 0, "{:?}", self.messages());
        out
    }
    pub fn adjoint(&mut self, unknowns: &[u32], knowns: &[u32], seed: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; knowns.len()];
        // SAFETY: matching lengths.
        let s = unsafe {
            fmi3GetAdjointDerivative(
                self.handle,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                seed.as_ptr(),
                seed.len(),
                out.as_mut_ptr(),
                out.len(),
            )
        };
        assert_eq!(s, 0, "{:?}", self.messages());
        out
    }
    pub fn messages(&self) -> Vec<String> {
        self.log.lock().unwrap().iter().map(|m| m.1.clone()).collect()
    }
    pub fn last_message(&self) -> String {
        self.messages().last().cloned().unwrap_or_default()
    }
    /// All outputs: state, tension, cable_length.
    pub fn outputs(&mut self) -> Vec<f64> {
        let vrs = output_vrs(self.model);
        self.get_f64(&vrs)
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: live handle, freed once.
        unsafe { fmi3FreeInstance(self.handle) }
    }
}

pub fn output_vrs(m: ModelId) -> Vec<u32> {
    let (ns, nc) = (m.n_states(), m.n_cables());
    let mut v: Vec<u32> = (0..ns).map(|i| VariableId::State(i).vr()).collect();
    v.extend((0..nc).map(|j| VariableId::Tension(j).vr()));
    v.extend((0..nc).map(|j| VariableId::CableLength(j).vr()));
    v
}

pub fn rest_vrs(m: ModelId) -> Vec<u32> {
    (0..m.n_cables()).map(|j| VariableId::RestLength(j).vr()).collect()
}

/// Resident set size of this process, bytes.
pub fn rss() -> usize {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: usize = s.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

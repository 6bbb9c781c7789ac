//! The serialized FMU-state format, version 2. Little-endian throughout:
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `USPNFMUS` |
//! | 4 | format version (u32) = 2 |
//! | 1 | model (0 = UltraSpine2D, 1 = UltraSpine3D) |
//! | 1 | phase (0 instantiated, 1 initialization, 2 step, 3 terminated, 4 event, 5 continuous time) |
//! | 4 + 4 | number of states ns, number of cables nc (u32) |
//! | 5 × 8 | stiffness, damping, gravity, node_mass, internal_step (f64) |
//! | 4 × 4 + 1 | variant, integrator, noise_seed, max_internal_steps_per_communication_step (i32), noise (u8) |
//! | ns × 8 | initial_state |
//! | nc × 8 | rest_length (current inputs) |
//! | 8 + 1 + 8 | start time (f64), has stop time (u8), stop time (f64) |
//! | 8 | internal steps taken (u64) |
//! | ns × 8 | state |
//! | 1 + 16 | has disturbance stream (u8), stream position (u128) |
//! | 8 | FNV-1a 64 checksum of everything before it |
//!
//! Loading checks the magic, checksum, version, model, phase, sizes and total length here, and
//! then the instance checks the values through the same validation as the setters and a fresh
//! instance (`Instance::deserialize`).
//!
//! Version 1 (before the phase and `max_internal_steps_per_communication_step` were stored) is
//! refused: restoring it would have to guess the phase, which is what left restored instances
//! in `Instantiated` (issue 14).

use crate::instance::{Config, Phase};
use crate::vars::ModelId;

/// The magic bytes.
pub const MAGIC: &[u8; 8] = b"USPNFMUS";
/// The format version.
pub const VERSION: u32 = 2;

/// The content of a serialized state.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded {
    /// Model.
    pub model: ModelId,
    /// The phase of the instance the state was taken from (restored with it, so that the
    /// importer continues without further calls, FMI 3.0.2 §2.2.6.4).
    pub phase: Phase,
    /// Parameters.
    pub cfg: Config,
    /// Inputs.
    pub u: Vec<f64>,
    /// Start time.
    pub start_time: f64,
    /// Stop time, if defined.
    pub stop_time: Option<f64>,
    /// Internal steps since the start.
    pub steps: u64,
    /// State.
    pub state: Vec<f64>,
    /// Disturbance stream position, if noise is on.
    pub stream_position: Option<u128>,
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Encode.
pub fn encode(d: &Decoded) -> Vec<u8> {
    let mut b = Vec::with_capacity(128 + 8 * (2 * d.state.len() + d.u.len()));
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.push(match d.model {
        ModelId::Spine2D => 0,
        ModelId::Spine3D => 1,
    });
    b.push(d.phase.code());
    b.extend_from_slice(&(d.state.len() as u32).to_le_bytes());
    b.extend_from_slice(&(d.u.len() as u32).to_le_bytes());
    let c = &d.cfg;
    for v in [c.stiffness, c.damping, c.gravity, c.node_mass, c.internal_step] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in [c.variant, c.integrator, c.noise_seed, c.max_steps] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.push(u8::from(c.noise));
    for v in &c.initial_state {
        b.extend_from_slice(&v.to_le_bytes());
    }
    for v in &d.u {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&d.start_time.to_le_bytes());
    b.push(u8::from(d.stop_time.is_some()));
    b.extend_from_slice(&d.stop_time.unwrap_or(0.0).to_le_bytes());
    b.extend_from_slice(&d.steps.to_le_bytes());
    for v in &d.state {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.push(u8::from(d.stream_position.is_some()));
    b.extend_from_slice(&d.stream_position.unwrap_or(0).to_le_bytes());
    let sum = fnv1a(&b);
    b.extend_from_slice(&sum.to_le_bytes());
    b
}

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        a.copy_from_slice(&self.b[self.pos..self.pos + N]);
        self.pos += N;
        a
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
    fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.f64()).collect()
    }
}

/// The encoded size for these counts.
pub fn encoded_len(ns: usize, nc: usize) -> usize {
    8 + 4 + 1 + 1 + 8 + 40 + 17 + 8 * ns + 8 * nc + 17 + 8 + 8 * ns + 17 + 8
}

/// Decode and check a serialized state for an instance of `expected`.
pub fn decode(bytes: &[u8], expected: ModelId) -> Result<Decoded, String> {
    if bytes.len() < 30 || &bytes[..8] != MAGIC {
        return Err("not an UltraSpine FMU state (bad magic bytes)".into());
    }
    // The checksum first: any corruption is reported as such, whatever field it hit.
    let body = bytes.len() - 8;
    let stored = u64::from_le_bytes(bytes[body..].try_into().expect("8 bytes"));
    if stored != fnv1a(&bytes[..body]) {
        return Err(format!(
            "serialized state is corrupt or truncated (checksum mismatch over {} bytes)",
            bytes.len()
        ));
    }
    let mut r = Reader { b: bytes, pos: 8 };
    let version = r.u32();
    if version != VERSION {
        return Err(format!(
            "serialized state format version {version} is not supported (this FMU reads version {VERSION} only; \
             version 1, which stored no phase, must be re-created with this FMU)"
        ));
    }
    let model = match r.u8() {
        0 => ModelId::Spine2D,
        1 => ModelId::Spine3D,
        m => return Err(format!("serialized state names unknown model {m}")),
    };
    if model != expected {
        return Err(format!(
            "serialized state is of {}, this instance is {}",
            model.identifier(),
            expected.identifier()
        ));
    }
    let phase_code = r.u8();
    let phase =
        Phase::from_code(phase_code).ok_or_else(|| format!("serialized state names unknown phase {phase_code}"))?;
    let (ns, nc) = (r.u32() as usize, r.u32() as usize);
    if ns != model.n_states() || nc != model.n_cables() {
        return Err(format!(
            "serialized state has {ns} states and {nc} cables, expected {} and {}",
            model.n_states(),
            model.n_cables()
        ));
    }
    if bytes.len() != encoded_len(ns, nc) {
        return Err(format!(
            "serialized state has {} bytes, expected {}",
            bytes.len(),
            encoded_len(ns, nc)
        ));
    }
    let (stiffness, damping, gravity, node_mass, internal_step) = (r.f64(), r.f64(), r.f64(), r.f64(), r.f64());
    let (variant, integrator, noise_seed, max_steps) = (r.i32(), r.i32(), r.i32(), r.i32());
    let noise = r.u8() != 0;
    let initial_state = r.vec(ns);
    let u = r.vec(nc);
    let start_time = r.f64();
    let has_stop = r.u8() != 0;
    let stop = r.f64();
    let steps = u64::from_le_bytes(r.take());
    let state = r.vec(ns);
    let has_stream = r.u8() != 0;
    let stream = u128::from_le_bytes(r.take());
    Ok(Decoded {
        model,
        phase,
        cfg: Config {
            stiffness,
            damping,
            gravity,
            node_mass,
            internal_step,
            variant,
            integrator,
            noise,
            noise_seed,
            max_steps,
            initial_state,
        },
        u,
        start_time,
        stop_time: has_stop.then_some(stop),
        steps,
        state,
        stream_position: has_stream.then_some(stream),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Decoded {
        let m = ModelId::Spine2D;
        Decoded {
            model: m,
            phase: Phase::Step,
            cfg: Config::start(m),
            u: m.start_rest_lengths(),
            start_time: 0.5,
            stop_time: Some(2.0),
            steps: 42,
            state: m.start_state(),
            stream_position: Some(7),
        }
    }

    #[test]
    fn round_trip() {
        let d = sample();
        let b = encode(&d);
        assert_eq!(b.len(), encoded_len(6, 4));
        assert_eq!(b[8..12], 2u32.to_le_bytes());
        assert_eq!(decode(&b, ModelId::Spine2D).unwrap(), d);
    }

    #[test]
    fn corruption_is_detected() {
        let b = encode(&sample());
        let mut c = b.clone();
        c[40] ^= 1;
        assert!(decode(&c, ModelId::Spine2D).unwrap_err().contains("checksum"));
        assert!(
            decode(&b[..b.len() - 1], ModelId::Spine2D)
                .unwrap_err()
                .contains("bytes")
        );
        assert!(decode(&b, ModelId::Spine3D).unwrap_err().contains("UltraSpine2D"));
        let mut v = b[..b.len() - 8].to_vec();
        v[8] = 9;
        let sum = fnv1a(&v);
        v.extend_from_slice(&sum.to_le_bytes());
        assert!(decode(&v, ModelId::Spine2D).unwrap_err().contains("version 9"));
        assert!(decode(b"garbage", ModelId::Spine2D).unwrap_err().contains("magic"));
        // The previous format is refused by name, not misread.
        let mut v1 = b[..b.len() - 8].to_vec();
        v1[8..12].copy_from_slice(&1u32.to_le_bytes());
        let sum = fnv1a(&v1);
        v1.extend_from_slice(&sum.to_le_bytes());
        assert!(
            decode(&v1, ModelId::Spine2D)
                .unwrap_err()
                .contains("version 1 is not supported")
        );
        let mut p = b[..b.len() - 8].to_vec();
        p[13] = 9;
        let sum = fnv1a(&p);
        p.extend_from_slice(&sum.to_le_bytes());
        assert!(decode(&p, ModelId::Spine2D).unwrap_err().contains("unknown phase 9"));
    }
}

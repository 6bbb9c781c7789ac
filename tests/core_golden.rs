//! A canonical scenario pinned by a digest of its final state's bits. Determinism across
//! builds (compiler flags, refactors of the physics, a `fast-math`-like change) shows up here
//! first; a deliberate change of the physics updates the constant, with the reason in the commit.
//!
//! Scenario: `bend3d` (physical, RK4 h = 1e-4, 1 ms control), noise on with seed 42, the
//! feedforward input for 100 control steps. Both the step count and the digest are stored, so
//! a failure says whether the scenario or the arithmetic changed.

use ultraspine_core::{Spine, Task, TaskName};

/// (control steps, FNV-1a digest of the final state's bit patterns).
///
/// Changed once, from `0xf462_4959_a957_da88`, when plain-`f64` stepping of the physical
/// variant moved to the specialised kernel (`core/src/kernel.rs`: Newton–Euler form, its own
/// sine and cosine): the same dynamics in another operation order. Over this scenario the
/// kernel's states stay within 3.3e-15 (norm-wise relative) of the generic path's, which
/// produced the old digest.
///
/// Changed a second time, from `0x5639_a777_8c05_e8f7`, when the product stopped calling the
/// platform libm (`core/src/math.rs`): the disturbance's Gaussian samples now come from the
/// polar method on the portable logarithm instead of `rand_distr`'s ziggurat on glibc's `exp`
/// and `ln` (another stream for the same seed), and the reference, the inverse statics and the
/// generic path take the kernel's own sine and cosine. (This scenario's old digest happened to
/// survive glibc's FMA variants being masked; the shipped bend2d benchmark did not.)
const GOLDEN: (usize, u64) = (100, 0xebf0_be8c_b742_508e);

fn fnv1a(bits: impl Iterator<Item = u64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bits {
        for byte in b.to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn run() -> u64 {
    let task = Task::new(TaskName::Bend3d, 3).unwrap();
    let mut params = task.params().clone();
    params.noise.enabled = true;
    params.noise.seed = 42;
    let mut spine = Spine::with_state(params, task.initial_state()).unwrap();
    for k in 0..GOLDEN.0 {
        spine.control_step(task.reference_input(k)).unwrap();
    }
    fnv1a(spine.state().iter().map(|v| v.to_bits()))
}

#[test]
fn canonical_scenario_digest_is_stable() {
    let digest = run();
    assert_eq!(digest, run(), "two runs in one process differ");
    assert_eq!(digest, GOLDEN.1, "digest {digest:#018x} differs from the golden one");
}

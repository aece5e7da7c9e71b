//! Workspace-level integration tests and benchmarks of ce150. The only code here is what the
//! benchmarks and the instruction-count workloads share.

// The core tests' one generator, shared rather than written again.
#[path = "../crates/ce150-core/tests/common/rng.rs"]
mod rng;

/// `n` measurement/reference quadruples (ψ, φ, ψ_ref, φ_ref) around hover, rad, from a
/// fixed-seed xorshift: varied, so nothing is constant-folded, and the same on every run. The
/// measurements walk in steps of at most 5 mrad a sample (what an encoder on the rig can give at
/// 1 kHz), so the controller's fault screen takes its normal path, not the bridging one; the
/// references jump as a program's steps do.
pub fn seeded_inputs(n: usize) -> Vec<[f64; 4]> {
    let mut x = rng::XorShift64::new(0x9E37_79B9_7F4A_7C15);
    let mut next = || (x.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    let mut q = [0.0f64; 2];
    let limits = [0.2, 0.5];
    (0..n)
        .map(|_| {
            for (qi, lim) in q.iter_mut().zip(limits) {
                *qi = (*qi + 0.01 * next()).clamp(-lim, lim);
            }
            [q[0], q[1], 0.3 * next(), 0.6 * next()]
        })
        .collect()
}

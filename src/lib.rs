//! Workspace-level integration tests and benchmarks of ce150. The only code here is what the
//! benchmarks and the instruction-count workloads share.

// The core tests' one generator, shared rather than written again.
#[path = "../crates/ce150-core/tests/common/rng.rs"]
mod rng;

/// `n` measurement/reference quadruples (ψ, φ, ψ_ref, φ_ref) around hover, rad, from a
/// fixed-seed xorshift: varied, so nothing is constant-folded, and the same on every run.
pub fn seeded_inputs(n: usize) -> Vec<[f64; 4]> {
    let mut x = rng::XorShift64::new(0x9E37_79B9_7F4A_7C15);
    let mut next = || (x.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
    (0..n)
        .map(|_| [0.2 * next(), 0.5 * next(), 0.3 * next(), 0.6 * next()])
        .collect()
}

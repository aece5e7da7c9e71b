//! Exact zero-order-hold discretisation of small linear systems, done once in `f64`.

use nalgebra::SMatrix;

/// Φ = e^{Ah} and Ψ = ∫₀ʰ e^{Aτ} dτ, so that the ZOH discretisation of ẋ = Ax + Bu is
/// x⁺ = Φx + ΨB u.
///
/// Scaling and squaring: the Taylor series is summed for h/2ˢ with ‖A‖h/2ˢ ≤ ½ (terms until
/// they stop changing the sum), then doubled s times with Φ(2t) = Φ(t)², Ψ(2t) = Ψ(t) + Φ(t)Ψ(t).
/// Accurate to a few ulps of ‖Φ‖ for the well-scaled systems of this crate.
pub fn zoh<const N: usize>(
    a: &SMatrix<f64, N, N>,
    h: f64,
) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
    let norm = a.iter().fold(0.0f64, |m, x| m.max(x.abs())) * N as f64 * h;
    let mut s = 0u32;
    let mut scaled = norm;
    while scaled > 0.5 && s < 60 {
        scaled *= 0.5;
        s += 1;
    }
    let t = h / libm::pow(2.0, f64::from(s));
    let at = a * t;
    let eye = SMatrix::<f64, N, N>::identity();
    // Φ = Σ (At)^k / k!, Ψ = t Σ (At)^k / (k+1)!
    let mut phi = eye;
    let mut psi = eye * t;
    let mut term = eye;
    for k in 1..30 {
        term = term * at / k as f64;
        phi += term;
        psi += term * (t / (k + 1) as f64);
        if term.iter().all(|x| x.abs() < 1e-18) {
            break;
        }
    }
    for _ in 0..s {
        psi = psi + phi * psi;
        phi = phi * phi;
    }
    (phi, psi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    #[test]
    fn harmonic_oscillator_is_exact() {
        // ẋ = [[0, 1], [-w², 0]] x: Φ = [[cos, sin/w], [-w sin, cos]].
        let w = 3.0;
        let h = 0.7;
        let a = Matrix2::new(0.0, 1.0, -w * w, 0.0);
        let (phi, psi) = zoh(&a, h);
        let (s, c) = (libm::sin(w * h), libm::cos(w * h));
        let want = Matrix2::new(c, s / w, -w * s, c);
        assert!((phi - want).abs().max() < 1e-13, "{phi} vs {want}");
        // Ψ = A⁻¹(Φ − I) when A is invertible.
        let want_psi = a.try_inverse().unwrap() * (want - Matrix2::identity());
        assert!((psi - want_psi).abs().max() < 1e-13);
    }
}

//! The plant linearised about a state and an input: the analytic Jacobians A = ∂f/∂x (9×9),
//! B = ∂f/∂u (9×2) of [`Plant::derivatives`] and the measurement C (2×9), in f64, and the
//! operating point (trim) at which to take them. See `docs/linear.md`.

use core::fmt;

use nalgebra::SMatrix;

use crate::plant::{PHI, PHI_DOT, PSI, PSI_DOT, Plant, PlantState, W1, W2, X1, X2, XR};

/// ẋ ≈ A (x − x₀) + B (u − u₀), y = C x about an operating point; states as in
/// [`PlantState`], inputs (u₁, u₂) in MU, outputs the measured angles (elevation, azimuth) in
/// rad. Units of each entry are those of the row's derivative over the column's quantity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization {
    /// A = ∂f/∂x, 9×9 (s⁻¹, or the row's unit per the column's).
    pub a: SMatrix<f64, 9, 9>,
    /// B = ∂f/∂u, 9×2 (row unit per MU).
    pub b: SMatrix<f64, 9, 2>,
    /// C, 2×9: elevation and azimuth picked from the state (dimensionless).
    pub c: SMatrix<f64, 2, 9>,
}

/// An operating point the plant can hold at rest: the state and the constant inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OperatingPoint {
    /// The state at rest, motors at their trim speeds.
    pub state: PlantState<f64>,
    /// The inputs (u₁, u₂) that hold it, MU.
    pub u: [f64; 2],
}

/// Why a linearisation or a trim was refused; the `&'static str` names the value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinearizeError {
    /// The value is NaN or infinite.
    NonFinite(&'static str),
    /// An angle lies outside its stops, or an input or motor state outside ±u_max.
    OutsideLimits(&'static str),
    /// Holding the operating point needs more than u_max on this input.
    CannotHold(&'static str),
}

impl LinearizeError {
    /// The value the error is about.
    pub const fn field(&self) -> &'static str {
        match *self {
            Self::NonFinite(f) | Self::OutsideLimits(f) | Self::CannotHold(f) => f,
        }
    }
}

impl fmt::Display for LinearizeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite(n) => write!(f, "`{n}` must be finite"),
            Self::OutsideLimits(n) => write!(f, "`{n}` is outside the plant's stops or limits"),
            Self::CannotHold(n) => write!(
                f,
                "the operating point needs `{n}` beyond u_max: the plant cannot hold it"
            ),
        }
    }
}

impl core::error::Error for LinearizeError {}

/// Names of the state components, in [`PlantState`] order, as errors report them.
pub const STATE_NAMES: [&str; 9] = [
    "elevation",
    "elevation_rate",
    "azimuth",
    "azimuth_rate",
    "main_motor_lag",
    "main_rotor_speed",
    "tail_motor_lag",
    "tail_rotor_speed",
    "reaction_lag",
];

/// Names of the inputs, as errors report them.
pub const INPUT_NAMES: [&str; 2] = ["u1", "u2"];

/// Slope of the smoothed sign at `r` = v / band: 1/band inside the band, 0 outside (on the
/// band's edge the inner, linear branch, as [`Plant::derivatives`] evaluates it there).
fn sign_slope(v: f64, inv_band: f64) -> f64 {
    if (v * inv_band).abs() <= 1.0 {
        inv_band
    } else {
        0.0
    }
}

impl Plant<f64> {
    /// The Jacobians of [`Plant::derivatives`] at `state` and already admissible inputs `u`
    /// (MU, |uᵢ| ≤ u_max), disturbances zero (they enter additively, as accelerations).
    ///
    /// Refused, naming the value: a non-finite component, an angle outside its stops, a motor
    /// state or an input outside ±u_max.
    ///
    /// ```
    /// use ce150_core::{DEG, Params, Plant};
    /// let plant = Plant::<f64>::new(Params::default()).unwrap();
    /// let op = plant.operating_point(30.0 * DEG, 0.0).unwrap();
    /// let lin = plant.linearize(&op.state, op.u).unwrap();
    /// // Gravity's stiffness above the horizontal: ∂ψ̈/∂ψ = mgl sin ψ / a_ψ > 0.
    /// assert!((lin.a[(1, 0)] - 0.0383 * 0.5 / 4.37e-3).abs() < 1e-9);
    /// let mut x = op.state;
    /// x[0] = 60.0 * DEG;
    /// assert_eq!(plant.linearize(&x, op.u).unwrap_err().field(), "elevation");
    /// ```
    pub fn linearize(
        &self,
        state: &PlantState<f64>,
        u: [f64; 2],
    ) -> Result<Linearization, LinearizeError> {
        let p = *self.params();
        for (v, name) in state.iter().zip(STATE_NAMES) {
            if !v.is_finite() {
                return Err(LinearizeError::NonFinite(name));
            }
        }
        for (v, name) in u.iter().zip(INPUT_NAMES) {
            if !v.is_finite() {
                return Err(LinearizeError::NonFinite(name));
            }
            if v.abs() > p.u_max {
                return Err(LinearizeError::OutsideLimits(name));
            }
        }
        let limits = [
            (PSI, p.psi_min, p.psi_max),
            (PHI, p.phi_min, p.phi_max),
            (X1, -p.u_max, p.u_max),
            (W1, -p.u_max, p.u_max),
            (X2, -p.u_max, p.u_max),
            (W2, -p.u_max, p.u_max),
            (XR, -p.u_max, p.u_max),
        ];
        for (i, lo, hi) in limits {
            if state[i] < lo || state[i] > hi {
                return Err(LinearizeError::OutsideLimits(STATE_NAMES[i]));
            }
        }

        let (psi, psi_dot, phi_dot) = (state[PSI], state[PSI_DOT], state[PHI_DOT]);
        let (w1, w2, xr) = (state[W1], state[W2], state[XR]);
        let (s, c) = libm::sincos(psi);
        let inv_band = 1.0 / p.coulomb_band;
        let inv_a = 1.0 / p.a_psi;
        let mut a = SMatrix::<f64, 9, 9>::zeros();
        let mut b = SMatrix::<f64, 9, 2>::zeros();

        // Elevation: a_ψ ψ̈ = τ₁(ω₁) − c_cf φ̇² s c − (C_ψ sgn ψ̇ + B_ψ ψ̇) − mgl c − k_G φ̇ ω₁ s.
        a[(PSI, PSI_DOT)] = 1.0;
        a[(PSI_DOT, PSI)] = (-p.c_cf * phi_dot * phi_dot * (c * c - s * s) + p.mgl * s
            - p.k_g * phi_dot * w1 * c)
            * inv_a;
        a[(PSI_DOT, PSI_DOT)] = -(p.c_psi * sign_slope(psi_dot, inv_band) + p.b_psi) * inv_a;
        a[(PSI_DOT, PHI_DOT)] = (-2.0 * p.c_cf * phi_dot * s * c - p.k_g * w1 * s) * inv_a;
        a[(PSI_DOT, W1)] = (2.0 * p.a1 * w1.abs() + p.b1 - p.k_g * phi_dot * s) * inv_a;

        // Azimuth: a_ψ c φ̈ = N, N = τ₂(ω₂) − (C_φ sgn φ̇ + B_φ φ̇) − K (x_r + (T_z/T_p)(u₁ − x_r)).
        let tz_tp = p.t_z / p.t_p;
        let tau_f2 = p.c_phi * sign_slope_value(phi_dot, inv_band) + p.b_phi * phi_dot;
        let n = p.a2 * w2 * w2.abs() + p.b2 * w2 - tau_f2 - p.k_r * (xr + tz_tp * (u[0] - xr));
        let inv_aphi = inv_a / c;
        a[(PHI, PHI_DOT)] = 1.0;
        // ∂(N / (a_ψ c))/∂ψ = N s / (a_ψ c²).
        a[(PHI_DOT, PSI)] = n * s * inv_aphi / c;
        a[(PHI_DOT, PHI_DOT)] = -(p.c_phi * sign_slope(phi_dot, inv_band) + p.b_phi) * inv_aphi;
        a[(PHI_DOT, W2)] = (2.0 * p.a2 * w2.abs() + p.b2) * inv_aphi;
        a[(PHI_DOT, XR)] = -p.k_r * (1.0 - tz_tp) * inv_aphi;
        b[(PHI_DOT, 0)] = -p.k_r * tz_tp * inv_aphi;

        // Motors: two lags each; the reaction torque's lag.
        let (r1, r2, rp) = (1.0 / p.t1, 1.0 / p.t2, 1.0 / p.t_p);
        a[(X1, X1)] = -r1;
        b[(X1, 0)] = r1;
        a[(W1, X1)] = r1;
        a[(W1, W1)] = -r1;
        a[(X2, X2)] = -r2;
        b[(X2, 1)] = r2;
        a[(W2, X2)] = r2;
        a[(W2, W2)] = -r2;
        a[(XR, XR)] = -rp;
        b[(XR, 0)] = rp;

        let mut cm = SMatrix::<f64, 2, 9>::zeros();
        cm[(0, PSI)] = 1.0;
        cm[(1, PHI)] = 1.0;
        Ok(Linearization { a, b, c: cm })
    }

    /// The state at rest at elevation `psi` and azimuth `phi` (rad) and the inputs that hold
    /// it: the main rotor balances gravity, the tail rotor the steady reaction torque.
    ///
    /// Refused, naming the value: a non-finite angle, an angle outside its stops, or an
    /// operating point whose trim needs more than u_max (`u2`: [`Params::validate`](crate::Params::validate) already
    /// requires full main thrust to lift the body at the horizontal, so `u1` always suffices).
    ///
    /// ```
    /// use ce150_core::{Params, Plant};
    /// let plant = Plant::<f64>::new(Params::default()).unwrap();
    /// let op = plant.operating_point(0.0, 0.0).unwrap();
    /// assert!((op.u[0] - 0.561).abs() < 5e-4);
    /// // A tail rotor too weak to balance the reaction torque K·u₁ within u_max.
    /// let weak = Plant::<f64>::new(Params { a2: 1e-4, b2: 0.0, ..Params::default() }).unwrap();
    /// assert_eq!(weak.operating_point(0.0, 0.0).unwrap_err().field(), "u2");
    /// ```
    pub fn operating_point(&self, psi: f64, phi: f64) -> Result<OperatingPoint, LinearizeError> {
        let p = *self.params();
        for (v, name, lo, hi) in [
            (psi, STATE_NAMES[PSI], p.psi_min, p.psi_max),
            (phi, STATE_NAMES[PHI], p.phi_min, p.phi_max),
        ] {
            if !v.is_finite() {
                return Err(LinearizeError::NonFinite(name));
            }
            if v < lo || v > hi {
                return Err(LinearizeError::OutsideLimits(name));
            }
        }
        // Params::trim saturates; the unsaturated values decide whether the point can be held.
        let u1 = p.main_propeller().speed_for(p.mgl * libm::cos(psi));
        let u2 = p.tail_propeller().speed_for(p.k_r * u1);
        for (v, name) in [(u1, INPUT_NAMES[0]), (u2, INPUT_NAMES[1])] {
            if v.abs() > p.u_max {
                return Err(LinearizeError::CannotHold(name));
            }
        }
        Ok(OperatingPoint {
            state: self.trimmed_state(psi, phi),
            u: [u1, u2],
        })
    }
}

/// The smoothed sign itself, as [`Plant::derivatives`] evaluates it.
fn sign_slope_value(v: f64, inv_band: f64) -> f64 {
    (v * inv_band).clamp(-1.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::XorShift64;
    use crate::{DEG, Params};

    fn uniform(r: &mut XorShift64, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((r.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// Every entry of A and B against central differences of `derivatives` (h = 1e-6), at
    /// random states with Coulomb friction on and rates outside its band (where the Jacobian is
    /// smooth) and inside it.
    #[test]
    fn jacobians_match_central_differences() {
        let params = Params {
            c_psi: 2e-3,
            c_phi: 3e-3,
            coulomb_band: 0.05,
            ..Params::default()
        };
        let plant = Plant::<f64>::new(params).unwrap();
        let mut r = XorShift64::new(0x5eed_1234);
        let h = 1e-6;
        for k in 0..200 {
            let mut x = PlantState::<f64>::zeros();
            x[PSI] = uniform(&mut r, -44.0, 44.0) * DEG;
            x[PHI] = uniform(&mut r, -120.0, 120.0) * DEG;
            // Rates: half the draws inside the Coulomb band, half well outside (never within h
            // of its edge, where the smoothed sign has a kink).
            let (lo, hi) = if k % 2 == 0 {
                (-0.04, 0.04)
            } else {
                (0.1, 2.0)
            };
            x[PSI_DOT] = uniform(&mut r, lo, hi);
            x[PHI_DOT] = -uniform(&mut r, lo, hi);
            for i in [X1, W1, X2, W2, XR] {
                x[i] = uniform(&mut r, -0.9, 0.9);
            }
            let u = [uniform(&mut r, -0.9, 0.9), uniform(&mut r, -0.9, 0.9)];
            let lin = plant.linearize(&x, u).unwrap();
            let f = |x: &PlantState<f64>, u: [f64; 2]| plant.derivatives(x, u, [0.0, 0.0]);
            for j in 0..9 {
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let col = (f(&xp, u) - f(&xm, u)) / (2.0 * h);
                for i in 0..9 {
                    let (got, want) = (lin.a[(i, j)], col[i]);
                    assert!(
                        (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                        "draw {k}: A[{i},{j}] = {got}, central difference {want}"
                    );
                }
            }
            for j in 0..2 {
                let (mut up, mut um) = (u, u);
                up[j] += h;
                um[j] -= h;
                let col = (f(&x, up) - f(&x, um)) / (2.0 * h);
                for i in 0..9 {
                    let (got, want) = (lin.b[(i, j)], col[i]);
                    assert!(
                        (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                        "draw {k}: B[{i},{j}] = {got}, central difference {want}"
                    );
                }
            }
        }
    }

    /// model.md §3: about +30° a real unstable pole near +1.9 s⁻¹, about −30° a lightly damped
    /// pair near −0.21 ± 2.08j s⁻¹; analytically s² + (B_ψ/a_ψ)s ∓ mgl sin 30°/a_ψ = 0. The
    /// eigenvalues of the whole A, whose other poles are the motors', the reaction lag and the
    /// azimuth's.
    #[test]
    fn poles_match_the_quoted_ones() {
        let plant = Plant::<f64>::new(Params::default()).unwrap();
        let eig = |psi: f64| {
            let op = plant.operating_point(psi * DEG, 0.0).unwrap();
            let lin = plant.linearize(&op.state, op.u).unwrap();
            lin.a.complex_eigenvalues()
        };
        let up = eig(30.0);
        let unstable = up.iter().map(|z| z.re).fold(f64::NEG_INFINITY, f64::max);
        assert!((unstable - 1.9).abs() < 0.01, "largest pole {unstable}");
        assert!(up.iter().all(|z| z.im.abs() < 1e-9), "{up:?}");
        let down = eig(-30.0);
        let pair = down.iter().find(|z| z.im > 1.0).expect("a complex pair");
        assert!((pair.re + 0.21).abs() < 0.005, "{pair}");
        assert!((pair.im - 2.08).abs() < 0.005, "{pair}");
        // The rest: 0 (azimuth), −B_φ/a_φ, −1/T₁ and −1/T₂ twice, −1/T_p.
        let p = Params::default();
        let mut want = [
            0.0,
            -p.b_phi / (p.a_psi * libm::cos(30.0 * DEG)),
            -1.0 / p.t1,
            -1.0 / p.t1,
            -1.0 / p.t2,
            -1.0 / p.t2,
            -1.0 / p.t_p,
        ];
        let mut got: [f64; 7] = [0.0; 7];
        let mut n = 0;
        for z in &down {
            if z.im.abs() < 1e-6 {
                got[n] = z.re;
                n += 1;
            }
        }
        assert_eq!(n, 7, "{down:?}");
        got.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        for (g, w) in got.iter().zip(want) {
            // The double poles of a Jordan block split by ~√ε.
            assert!((g - w).abs() < 1e-6, "{got:?} vs {want:?}");
        }
    }

    #[test]
    fn bad_points_name_the_value() {
        let plant = Plant::<f64>::new(Params::default()).unwrap();
        let op = plant.operating_point(0.0, 0.0).unwrap();
        let mut x = op.state;
        x[PSI_DOT] = f64::NAN;
        assert_eq!(
            plant.linearize(&x, op.u),
            Err(LinearizeError::NonFinite("elevation_rate"))
        );
        let mut x = op.state;
        x[PHI] = 3.0;
        assert_eq!(
            plant.linearize(&x, op.u),
            Err(LinearizeError::OutsideLimits("azimuth"))
        );
        let mut x = op.state;
        x[W2] = 1.5;
        assert_eq!(
            plant.linearize(&x, op.u),
            Err(LinearizeError::OutsideLimits("tail_rotor_speed"))
        );
        assert_eq!(
            plant.linearize(&op.state, [op.u[0], f64::INFINITY]),
            Err(LinearizeError::NonFinite("u2"))
        );
        assert_eq!(
            plant.linearize(&op.state, [1.2, 0.0]),
            Err(LinearizeError::OutsideLimits("u1"))
        );
        assert_eq!(
            plant.operating_point(f64::NAN, 0.0),
            Err(LinearizeError::NonFinite("elevation"))
        );
        assert_eq!(
            plant.operating_point(0.0, -2.5),
            Err(LinearizeError::OutsideLimits("azimuth"))
        );
        // The tail needs K·u₁ = 9.1e-4 N·m; a tail this weak cannot give it below u_max.
        let weak_tail = Plant::<f64>::new(Params {
            a2: 1e-4,
            b2: 0.0,
            u_max: 0.9,
            ..Params::default()
        })
        .unwrap();
        assert_eq!(
            weak_tail.operating_point(0.0, 0.0),
            Err(LinearizeError::CannotHold("u2"))
        );
    }
}

//! Physical parameters of the CE150, with the published defaults of `model.md` §3.

use crate::error::{ConfigError, in_range, non_negative, positive};
use crate::propeller::Propeller;

/// Physical parameters of the CE150 plant, SI units unless stated.
///
/// Defaults are the values published with the open Simulink model of the CE150
/// (JurCag/NN_for_FF_Compensation, `Param_HeliCE150_PID_FFCwithNN.m`), which cites the
/// Humosoft manual. No parameter table of the paper's reference \[13\] is public.
///
/// Angles follow `model.md` §1: elevation ψ from the horizontal, positive main rotor up;
/// the paper's trigonometric terms are read with θ = ψ + π/2.
///
/// ```
/// use ce150_core::Params;
/// let p = Params::default();
/// assert!(p.validate().is_ok());
/// let bad = Params { t1: 0.0, ..Params::default() };
/// assert_eq!(bad.validate().unwrap_err().field(), "t1");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// a_ψ, moment of inertia about the horizontal (elevation) axis, kg·m². Default 4.37e-3.
    pub a_psi: f64,
    /// m·g·l, gravity torque at the horizontal, N·m. Default 0.0383.
    pub mgl: f64,
    /// B_ψ, viscous friction in elevation, N·m·s/rad. Default 1.84e-3.
    pub b_psi: f64,
    /// C_ψ, Coulomb friction in elevation, N·m. Default 0 (not published).
    pub c_psi: f64,
    /// k_G, gyroscopic coefficient, N·m·s/(rad·MU). Default 0.015.
    pub k_g: f64,
    /// c_cf, centrifugal coefficient, kg·m². Default = a_ψ (slender body; the paper's `m l` is
    /// one length short of a torque).
    pub c_cf: f64,
    /// B_φ, viscous friction in azimuth, N·m·s/rad. Default 8.69e-3.
    pub b_phi: f64,
    /// C_φ, Coulomb friction in azimuth, N·m. Default 0 (not published).
    pub c_phi: f64,
    /// a₁, quadratic coefficient of the main propeller, N·m/MU². Default 0.105.
    pub a1: f64,
    /// b₁, linear coefficient of the main propeller, N·m/MU. Default 0.00936.
    pub b1: f64,
    /// a₂, quadratic coefficient of the tail propeller, N·m/MU². Default 0.033.
    pub a2: f64,
    /// b₂, linear coefficient of the tail propeller, N·m/MU. Default 0.0294.
    pub b2: f64,
    /// T₁, time constant of each of the main motor's two lags, s. Default 0.30.
    pub t1: f64,
    /// T₂, time constant of each of the tail motor's two lags, s. Default 0.25.
    pub t2: f64,
    /// K, DC gain of the main-rotor reaction torque on azimuth, N·m/MU. Default 0.00162.
    pub k_r: f64,
    /// T_z, zero time constant of the reaction torque, s. Default 2.7.
    pub t_z: f64,
    /// T_p, pole time constant of the reaction torque, s. Default 0.75.
    pub t_p: f64,
    /// Input saturation |u| ≤ u_max, MU. Default 1.
    pub u_max: f64,
    /// Velocity band over which Coulomb friction's sign is smoothed linearly, rad/s.
    /// Default 0.01. Irrelevant while C_ψ = C_φ = 0.
    pub coulomb_band: f64,
    /// Lower elevation stop, rad. Default −45°.
    pub psi_min: f64,
    /// Upper elevation stop, rad. Default +45°.
    pub psi_max: f64,
    /// Lower azimuth stop, rad. Default −130°.
    pub phi_min: f64,
    /// Upper azimuth stop, rad. Default +130°.
    pub phi_max: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self::PUBLISHED
    }
}

/// Degrees to radians.
pub(crate) const DEG: f64 = core::f64::consts::PI / 180.0;

impl Params {
    /// The published defaults (see the struct docs for provenance).
    pub const PUBLISHED: Self = Self {
        a_psi: 4.37e-3,
        mgl: 0.0383,
        b_psi: 1.84e-3,
        c_psi: 0.0,
        k_g: 0.015,
        c_cf: 4.37e-3,
        b_phi: 8.69e-3,
        c_phi: 0.0,
        a1: 0.105,
        b1: 0.00936,
        a2: 0.033,
        b2: 0.0294,
        t1: 0.30,
        t2: 0.25,
        k_r: 0.00162,
        t_z: 2.7,
        t_p: 0.75,
        u_max: 1.0,
        coulomb_band: 0.01,
        psi_min: -45.0 * DEG,
        psi_max: 45.0 * DEG,
        phi_min: -130.0 * DEG,
        phi_max: 130.0 * DEG,
    };

    /// Checks every field; the error names the first field that is wrong.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive(self.a_psi, "a_psi")?;
        positive(self.mgl, "mgl")?;
        non_negative(self.b_psi, "b_psi")?;
        non_negative(self.c_psi, "c_psi")?;
        in_range(self.k_g, -1.0, 1.0, "k_g")?;
        non_negative(self.c_cf, "c_cf")?;
        non_negative(self.b_phi, "b_phi")?;
        non_negative(self.c_phi, "c_phi")?;
        positive(self.a1, "a1")?;
        non_negative(self.b1, "b1")?;
        positive(self.a2, "a2")?;
        non_negative(self.b2, "b2")?;
        positive(self.t1, "t1")?;
        positive(self.t2, "t2")?;
        in_range(self.k_r, -1.0, 1.0, "k_r")?;
        non_negative(self.t_z, "t_z")?;
        positive(self.t_p, "t_p")?;
        in_range(self.u_max, 1e-6, 1.0, "u_max")?;
        positive(self.coulomb_band, "coulomb_band")?;
        // The azimuth inertia a_ψ cos ψ must stay positive: stops strictly inside ±90°.
        let lim = 89.0 * DEG;
        in_range(self.psi_min, -lim, lim, "psi_min")?;
        in_range(self.psi_max, -lim, lim, "psi_max")?;
        if self.psi_min >= self.psi_max {
            return Err(ConfigError::LimitsOutOfOrder("psi_max"));
        }
        in_range(self.phi_min, -1e3, 1e3, "phi_min")?;
        in_range(self.phi_max, -1e3, 1e3, "phi_max")?;
        if self.phi_min >= self.phi_max {
            return Err(ConfigError::LimitsOutOfOrder("phi_max"));
        }
        // Full thrust must lift the body at the horizontal, or no attitude can be held.
        if self.main_propeller().torque(self.u_max) <= self.mgl {
            return Err(ConfigError::OutOfRange("mgl"));
        }
        Ok(())
    }

    /// The main propeller's law τ₁(ω₁).
    pub const fn main_propeller(&self) -> Propeller {
        Propeller {
            a: self.a1,
            b: self.b1,
        }
    }

    /// The tail propeller's law τ₂(ω₂).
    pub const fn tail_propeller(&self) -> Propeller {
        Propeller {
            a: self.a2,
            b: self.b2,
        }
    }

    /// Azimuth inertia a_φ(ψ) = a_ψ cos ψ, kg·m².
    pub fn a_phi(&self, psi: f64) -> f64 {
        self.a_psi * libm::cos(psi)
    }

    /// Constant inputs that hold the body at rest at elevation `psi` (rad), MU.
    ///
    /// At rest the main rotor balances gravity, a₁u₁|u₁| + b₁u₁ = mgl cos ψ, and the tail
    /// rotor balances the steady reaction torque K u₁. Inputs beyond `u_max` are saturated.
    pub fn trim(&self, psi: f64) -> (f64, f64) {
        let u1 = self.main_propeller().speed_for(self.mgl * libm::cos(psi));
        let u2 = self.tail_propeller().speed_for(self.k_r * u1);
        (
            u1.clamp(-self.u_max, self.u_max),
            u2.clamp(-self.u_max, self.u_max),
        )
    }

    /// The same parameters with every physical coefficient multiplied by `1 + rel[i]`, in the
    /// order of [`Params::PHYSICAL_NAMES`]; stops, band and limits are kept.
    pub fn scaled(&self, rel: &[f64; 17]) -> Self {
        let mut p = *self;
        let fields = p.physical_mut();
        for (f, r) in fields.into_iter().zip(rel) {
            *f *= 1.0 + r;
        }
        p
    }

    /// Names of the physical coefficients, in the order [`Params::scaled`] uses.
    pub const PHYSICAL_NAMES: [&'static str; 17] = [
        "a_psi", "mgl", "b_psi", "c_psi", "k_g", "c_cf", "b_phi", "c_phi", "a1", "b1", "a2", "b2",
        "t1", "t2", "k_r", "t_z", "t_p",
    ];

    /// The physical coefficients, in the order of [`Params::PHYSICAL_NAMES`].
    pub fn physical(&self) -> [f64; 17] {
        let mut p = *self;
        p.physical_mut().map(|f| *f)
    }

    fn physical_mut(&mut self) -> [&mut f64; 17] {
        [
            &mut self.a_psi,
            &mut self.mgl,
            &mut self.b_psi,
            &mut self.c_psi,
            &mut self.k_g,
            &mut self.c_cf,
            &mut self.b_phi,
            &mut self.c_phi,
            &mut self.a1,
            &mut self.b1,
            &mut self.a2,
            &mut self.b2,
            &mut self.t1,
            &mut self.t2,
            &mut self.k_r,
            &mut self.t_z,
            &mut self.t_p,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_trim_matches_model_md() {
        let p = Params::default();
        let (u1, _) = p.trim(0.0);
        assert!((u1 - 0.561).abs() < 5e-4, "u1 = {u1}");
        let (u1, _) = p.trim(45.0 * DEG);
        assert!((u1 - 0.465).abs() < 5e-4, "u1 = {u1}");
        let (u1m, _) = p.trim(-45.0 * DEG);
        assert!((u1m - u1).abs() < 1e-12);
        let ratio = p.main_propeller().torque(1.0) / p.mgl;
        assert!((ratio - 2.99).abs() < 5e-3, "ratio = {ratio}");
    }

    #[test]
    fn every_bad_field_is_named() {
        let d = Params::default();
        let cases: [(Params, &str); 8] = [
            (
                Params {
                    a_psi: f64::NAN,
                    ..d
                },
                "a_psi",
            ),
            (Params { a_psi: -1.0, ..d }, "a_psi"),
            (Params { b_phi: -1e-3, ..d }, "b_phi"),
            (Params { t_p: 0.0, ..d }, "t_p"),
            (Params { u_max: 2.0, ..d }, "u_max"),
            (
                Params {
                    psi_min: 0.5,
                    psi_max: 0.4,
                    ..d
                },
                "psi_max",
            ),
            (Params { psi_max: 2.0, ..d }, "psi_max"),
            (Params { mgl: 0.2, ..d }, "mgl"),
        ];
        for (p, name) in cases {
            assert_eq!(p.validate().unwrap_err().field(), name);
        }
    }
}

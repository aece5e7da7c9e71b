//! Physical parameters of the CE150, with the published defaults of `model.md` §3.

use crate::DEG;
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

/// One field of [`Params`]: its name, unit and accessors.
#[derive(Clone, Copy, Debug)]
pub struct ParamField {
    /// The field's name.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// What it is.
    pub description: &'static str,
    /// Reads it.
    pub get: fn(&Params) -> f64,
    /// Writes it (unchecked: [`Params::validate`] afterwards).
    pub set: fn(&mut Params, f64),
}

macro_rules! field {
    ($name:ident, $unit:literal, $desc:literal) => {
        ParamField {
            name: stringify!($name),
            unit: $unit,
            description: $desc,
            get: |p| p.$name,
            set: |p, v| p.$name = v,
        }
    };
}

impl Default for Params {
    fn default() -> Self {
        Self::PUBLISHED
    }
}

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
    pub fn scaled(&self, rel: &[f64; Self::PHYSICAL]) -> Self {
        let mut p = *self;
        for (f, r) in Self::FIELDS.iter().zip(rel) {
            (f.set)(&mut p, (f.get)(self) * (1.0 + r));
        }
        p
    }

    /// Number of physical coefficients: the first entries of [`Params::FIELDS`], the ones
    /// [`Params::scaled`] scales and parameter draws deviate.
    pub const PHYSICAL: usize = 17;

    /// Every field, named as the struct, scenario files, logs and Python name it: the physical
    /// coefficients first, then the limits. Every other list of parameters derives from it.
    #[rustfmt::skip]
    pub const FIELDS: [ParamField; 23] = [
        field!(a_psi, "kg·m²", "moment of inertia about the elevation axis a_ψ"),
        field!(mgl, "N·m", "gravity torque at the horizontal m·g·l"),
        field!(b_psi, "N·m·s/rad", "viscous friction in elevation B_ψ"),
        field!(c_psi, "N·m", "Coulomb friction in elevation C_ψ"),
        field!(k_g, "N·m·s/(rad·MU)", "gyroscopic coefficient k_G"),
        field!(c_cf, "kg·m²", "centrifugal coefficient c_cf"),
        field!(b_phi, "N·m·s/rad", "viscous friction in azimuth B_φ"),
        field!(c_phi, "N·m", "Coulomb friction in azimuth C_φ"),
        field!(a1, "N·m/MU²", "quadratic coefficient of the main propeller a₁"),
        field!(b1, "N·m/MU", "linear coefficient of the main propeller b₁"),
        field!(a2, "N·m/MU²", "quadratic coefficient of the tail propeller a₂"),
        field!(b2, "N·m/MU", "linear coefficient of the tail propeller b₂"),
        field!(t1, "s", "time constant of each of the main motor's two lags T₁"),
        field!(t2, "s", "time constant of each of the tail motor's two lags T₂"),
        field!(k_r, "N·m/MU", "DC gain of the main rotor's reaction torque on azimuth K"),
        field!(t_z, "s", "zero time constant of the reaction torque T_z"),
        field!(t_p, "s", "pole time constant of the reaction torque T_p"),
        field!(u_max, "MU", "input saturation |u| ≤ u_max"),
        field!(coulomb_band, "rad/s", "velocity band over which Coulomb friction's sign is smoothed"),
        field!(psi_min, "rad", "lower elevation stop"),
        field!(psi_max, "rad", "upper elevation stop"),
        field!(phi_min, "rad", "lower azimuth stop"),
        field!(phi_max, "rad", "upper azimuth stop"),
    ];

    /// Names of the physical coefficients, in the order [`Params::scaled`] uses.
    pub const PHYSICAL_NAMES: [&'static str; Self::PHYSICAL] = {
        let mut names = [""; Self::PHYSICAL];
        let mut i = 0;
        while i < Self::PHYSICAL {
            names[i] = Self::FIELDS[i].name;
            i += 1;
        }
        names
    };

    /// The field named `name`.
    pub fn field(name: &str) -> Option<&'static ParamField> {
        Self::FIELDS.iter().find(|f| f.name == name)
    }

    /// The physical coefficients, in the order of [`Params::PHYSICAL_NAMES`].
    pub fn physical(&self) -> [f64; Self::PHYSICAL] {
        core::array::from_fn(|i| (Self::FIELDS[i].get)(self))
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

    #[test]
    fn the_field_table_names_every_field_once_in_order() {
        // The struct literal makes the compiler list every field; the table must set each one.
        let mut p = Params::default();
        for (i, f) in Params::FIELDS.iter().enumerate() {
            (f.set)(&mut p, i as f64);
            assert_eq!((f.get)(&p), i as f64, "{}", f.name);
        }
        let want = Params {
            a_psi: 0.0,
            mgl: 1.0,
            b_psi: 2.0,
            c_psi: 3.0,
            k_g: 4.0,
            c_cf: 5.0,
            b_phi: 6.0,
            c_phi: 7.0,
            a1: 8.0,
            b1: 9.0,
            a2: 10.0,
            b2: 11.0,
            t1: 12.0,
            t2: 13.0,
            k_r: 14.0,
            t_z: 15.0,
            t_p: 16.0,
            u_max: 17.0,
            coulomb_band: 18.0,
            psi_min: 19.0,
            psi_max: 20.0,
            phi_min: 21.0,
            phi_max: 22.0,
        };
        assert_eq!(p, want);
        assert_eq!(Params::PHYSICAL_NAMES[16], "t_p");
        assert_eq!(Params::field("mgl").map(|f| f.unit), Some("N·m"));
    }
}

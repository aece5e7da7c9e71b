//! The sliding surface σ = ė + k₁e (16) and the reaching law of eqs (22)–(27).

use crate::error::{ConfigError, coefficient, gain, in_range, non_negative, positive};
use crate::scalar::Scalar;

/// Sliding-mode gains in physical units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingConfig {
    /// k, convergence gain, rad/s² (per unit of |σ|^(2α−1)). Paper: 4 (ψ), 1 (φ).
    pub k: f64,
    /// k₁, surface slope, 1/s. Paper: 1.8 (ψ), 4 (φ).
    pub k1: f64,
    /// α ∈ [½, 1]: ½ is the paper's sign law, 1 the exponential law of ref. \[13\], between a
    /// finite-time law |σ|^(2α−1) sign σ.
    pub alpha: f64,
    /// Boundary-layer width on σ, rad/s; 0 (default) means the pure law. Inside the layer the
    /// switching term is linear in σ (sign → σ/width, |σ|^β sign σ → width^β σ/width).
    pub boundary_layer: f64,
}

/// The reaching term k·f(σ), its shape resolved once from α and the boundary layer, with k
/// folded into the coefficients where that saves a product.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Law<S: Scalar> {
    /// k sign σ (α = ½, no layer).
    Sign,
    /// k σ (α = 1).
    Linear,
    /// k sat(σ/w) = clamp(σ·k/w, −k, k) (α = ½ with a layer).
    SaturatedSign { k_inv_w: S::Gain, k: S },
    /// k |σ|^½ sign σ (α = ¾), linear with slope k w^(−½) inside |σ| < w.
    Root { w: S, k_slope: S::Gain },
    /// k |σ|^β sign σ, β = 2α − 1, linear with slope k w^(β−1) inside |σ| < w.
    Power { beta: S, w: S, k_slope: S::Gain },
}

/// Sliding surface and reaching law for one axis.
///
/// ```
/// use ce150_core::{SlidingConfig, SlidingSurface};
/// let smc = SlidingSurface::<f64>::new(&SlidingConfig { k: 4.0, k1: 1.8, alpha: 0.5, boundary_layer: 0.0 }).unwrap();
/// let (sigma, acc) = smc.desired_acceleration(0.1, 0.0, 0.0);
/// assert!((sigma - 0.18).abs() < 1e-12);
/// assert!((acc - (-4.0)).abs() < 1e-12);
/// assert!(SlidingSurface::<f64>::new(&SlidingConfig { alpha: 1.5, ..SlidingConfig::PAPER_ELEVATION }).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingSurface<S: Scalar> {
    k: S::Gain,
    k1: S::Gain,
    law: Law<S>,
}

impl SlidingConfig {
    /// The paper's elevation gains (§III): k = 4, k₁ = 1.8, sign law.
    pub const PAPER_ELEVATION: Self = Self {
        k: 4.0,
        k1: 1.8,
        alpha: 0.5,
        boundary_layer: 0.0,
    };
    /// The paper's azimuth gains (§III): k = 1, k₁ = 4, sign law.
    pub const PAPER_AZIMUTH: Self = Self {
        k: 1.0,
        k1: 4.0,
        alpha: 0.5,
        boundary_layer: 0.0,
    };

    /// Checks k, k₁ > 0, α ∈ [½, 1], boundary layer ≥ 0 (and > 0 for ½ < α < 1 is not
    /// required).
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive(self.k, "k")?;
        positive(self.k1, "k1")?;
        in_range(self.alpha, 0.5, 1.0, "alpha")?;
        non_negative(self.boundary_layer, "boundary_layer")?;
        Ok(())
    }
}

impl<S: Scalar> SlidingSurface<S> {
    /// Builds the law, validating the gains.
    pub fn new(cfg: &SlidingConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let beta = 2.0 * cfg.alpha - 1.0;
        let w = cfg.boundary_layer;
        let law = if beta >= 1.0 - 1e-12 {
            Law::Linear
        } else if beta <= 1e-12 {
            if w > 0.0 {
                // k first: it is the limit the law saturates at, and the likelier culprit.
                let k = coefficient(cfg.k, "k")?;
                Law::SaturatedSign {
                    k_inv_w: gain::<S>(cfg.k / w, "boundary_layer")?,
                    k,
                }
            } else {
                Law::Sign
            }
        } else if (beta - 0.5).abs() < 1e-12 {
            // α = ¾: |σ|^½ is a square root, far cheaper than a general power (and exact in
            // fixed point).
            Law::Root {
                w: coefficient(w, "boundary_layer")?,
                k_slope: gain::<S>(
                    if w > 0.0 { cfg.k / libm::sqrt(w) } else { 0.0 },
                    "boundary_layer",
                )?,
            }
        } else {
            let slope = if w > 0.0 {
                libm::pow(w, beta - 1.0)
            } else {
                0.0
            };
            Law::Power {
                beta: coefficient(beta, "alpha")?,
                w: coefficient(w, "boundary_layer")?,
                k_slope: gain::<S>(cfg.k * slope, "boundary_layer")?,
            }
        };
        Ok(Self {
            k: gain::<S>(cfg.k, "k")?,
            k1: gain::<S>(cfg.k1, "k1")?,
            law,
        })
    }

    /// σ = ė + k₁e.
    #[inline(always)]
    pub fn sigma(&self, e: S, e_dot: S) -> S {
        e_dot + e.scale(self.k1)
    }

    /// (σ, q̈_des) with q̈_des = q̈_ref − k₁ė − k|σ|^(2α−1) sign σ (eqs 25, 27); `e` = q − q_ref.
    #[inline(always)]
    pub fn desired_acceleration(&self, e: S, e_dot: S, qdd_ref: S) -> (S, S) {
        let sigma = self.sigma(e, e_dot);
        let reaching = match self.law {
            Law::Sign => sigma.signum0().scale(self.k),
            Law::Linear => sigma.scale(self.k),
            Law::SaturatedSign { k_inv_w, k } => sigma.scale(k_inv_w).clamp_to(-k, k),
            Law::Root { w, k_slope } => {
                let m = sigma.abs();
                if m < w {
                    sigma.scale(k_slope)
                } else {
                    m.sqrt().with_sign_of(sigma).scale(self.k)
                }
            }
            Law::Power { beta, w, k_slope } => {
                let m = sigma.abs();
                if m < w {
                    sigma.scale(k_slope)
                } else {
                    m.powf(beta).with_sign_of(sigma).scale(self.k)
                }
            }
        };
        (sigma, qdd_ref - e_dot.scale(self.k1) - reaching)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gain_fixed_point_cannot_hold_is_rejected_by_name() {
        let big = SlidingConfig {
            k: 20_000.0, // beyond a fixed-point gain's 2¹⁴
            ..SlidingConfig::PAPER_ELEVATION
        };
        assert!(SlidingSurface::<f64>::new(&big).is_ok());
        assert_eq!(
            SlidingSurface::<crate::I8F24>::new(&big),
            Err(ConfigError::Unrepresentable("k"))
        );
    }

    #[test]
    fn laws_match_their_formulas() {
        let base = SlidingConfig {
            k: 2.0,
            k1: 1.0,
            alpha: 0.5,
            boundary_layer: 0.0,
        };
        let sign = SlidingSurface::<f64>::new(&base).unwrap();
        assert_eq!(sign.desired_acceleration(0.0, 0.0, 0.3).1, 0.3);
        assert_eq!(sign.desired_acceleration(-0.5, 0.0, 0.0).1, 2.0);
        let lin = SlidingSurface::<f64>::new(&SlidingConfig { alpha: 1.0, ..base }).unwrap();
        // σ = 0.2 + 0.5 = 0.7; q̈ = −1·0.2 − 2·0.7
        assert!((lin.desired_acceleration(0.5, 0.2, 0.0).1 - (-1.6)).abs() < 1e-12);
        let ft = SlidingSurface::<f64>::new(&SlidingConfig {
            alpha: 0.75,
            ..base
        })
        .unwrap();
        // σ = 0.25, |σ|^0.5 = 0.5
        assert!((ft.desired_acceleration(0.25, 0.0, 0.0).1 - (-1.0)).abs() < 1e-12);
        let bl = SlidingSurface::<f64>::new(&SlidingConfig {
            boundary_layer: 0.5,
            ..base
        })
        .unwrap();
        assert!((bl.desired_acceleration(0.25, 0.0, 0.0).1 - (-1.0)).abs() < 1e-12);
        // Power law with a layer is continuous at its edge.
        let pl = SlidingSurface::<f64>::new(&SlidingConfig {
            alpha: 0.75,
            boundary_layer: 0.04,
            ..base
        })
        .unwrap();
        let inside = pl.desired_acceleration(0.04 - 1e-9, 0.0, 0.0).1;
        let outside = pl.desired_acceleration(0.04 + 1e-9, 0.0, 0.0).1;
        assert!((inside - outside).abs() < 1e-6);
    }
}

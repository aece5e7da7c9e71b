//! The nonlinear CE150 plant of `model.md` §2, integrated by RK4, with saturation and hard stops.

use nalgebra::{RealField, SVector, convert};

use crate::error::ConfigError;
use crate::params::Params;
use crate::rk4::rk4_step;

/// Plant state, nine components (angles in rad, rates in rad/s, motor states in MU):
///
/// | index | constant | meaning |
/// | --- | --- | --- |
/// | 0 | [`PSI`] | elevation ψ |
/// | 1 | [`PSI_DOT`] | elevation rate ψ̇ |
/// | 2 | [`PHI`] | azimuth φ |
/// | 3 | [`PHI_DOT`] | azimuth rate φ̇ |
/// | 4 | [`X1`] | main motor, first lag |
/// | 5 | [`W1`] | main rotor speed ω₁ |
/// | 6 | [`X2`] | tail motor, first lag |
/// | 7 | [`W2`] | tail rotor speed ω₂ |
/// | 8 | [`XR`] | reaction-torque lag state x_r |
pub type PlantState<T> = SVector<T, 9>;

/// Index of ψ in [`PlantState`].
pub const PSI: usize = 0;
/// Index of ψ̇.
pub const PSI_DOT: usize = 1;
/// Index of φ.
pub const PHI: usize = 2;
/// Index of φ̇.
pub const PHI_DOT: usize = 3;
/// Index of the main motor's first lag state.
pub const X1: usize = 4;
/// Index of the main rotor speed ω₁.
pub const W1: usize = 5;
/// Index of the tail motor's first lag state.
pub const X2: usize = 6;
/// Index of the tail rotor speed ω₂.
pub const W2: usize = 7;
/// Index of the reaction-torque lag state.
pub const XR: usize = 8;

/// Largest disturbance magnitude the plant accepts, rad/s²; larger values are clamped so the
/// state stays finite whatever the caller passes.
pub const MAX_DISTURBANCE: f64 = 1e4;

/// The CE150 plant: parameters converted once to the real type `T` (`f32` or `f64`).
#[derive(Clone, Copy, Debug)]
pub struct Plant<T> {
    params: Params,
    a_psi: T,
    inv_a_psi: T,
    mgl: T,
    b_psi: T,
    c_psi: T,
    k_g: T,
    c_cf: T,
    b_phi: T,
    c_phi: T,
    a1: T,
    b1: T,
    a2: T,
    b2: T,
    inv_t1: T,
    inv_t2: T,
    k_r: T,
    tz_over_tp: T,
    inv_tp: T,
    u_max: T,
    inv_band: T,
    psi_min: T,
    psi_max: T,
    phi_min: T,
    phi_max: T,
}

/// What was applied in a plant step, after saturation and sanitising.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Applied<T> {
    /// Inputs after saturation (non-finite inputs become 0), MU.
    pub u: [T; 2],
    /// `true` if an input was saturated or replaced.
    pub saturated: [bool; 2],
}

impl<T: RealField + Copy> Plant<T> {
    /// A plant with the given parameters, validated.
    ///
    /// ```
    /// use ce150_core::{Params, Plant};
    /// let plant = Plant::<f64>::new(Params::default()).unwrap();
    /// let mut x = plant.trimmed_state(0.0, 0.0);
    /// let (u1, u2) = Params::default().trim(0.0);
    /// for _ in 0..1000 { plant.step(&mut x, [u1, u2], [0.0, 0.0], 1e-3); }
    /// assert!(x[0].abs() < 1e-9);
    /// assert!(Plant::<f64>::new(Params { a_psi: -1.0, ..Params::default() }).is_err());
    /// ```
    pub fn new(params: Params) -> Result<Self, ConfigError> {
        params.validate()?;
        let p = params;
        let c = |x: f64| -> T { convert(x) };
        Ok(Self {
            params,
            a_psi: c(p.a_psi),
            inv_a_psi: c(1.0 / p.a_psi),
            mgl: c(p.mgl),
            b_psi: c(p.b_psi),
            c_psi: c(p.c_psi),
            k_g: c(p.k_g),
            c_cf: c(p.c_cf),
            b_phi: c(p.b_phi),
            c_phi: c(p.c_phi),
            a1: c(p.a1),
            b1: c(p.b1),
            a2: c(p.a2),
            b2: c(p.b2),
            inv_t1: c(1.0 / p.t1),
            inv_t2: c(1.0 / p.t2),
            k_r: c(p.k_r),
            tz_over_tp: c(p.t_z / p.t_p),
            inv_tp: c(1.0 / p.t_p),
            u_max: c(p.u_max),
            inv_band: c(1.0 / p.coulomb_band),
            psi_min: c(p.psi_min),
            psi_max: c(p.psi_max),
            phi_min: c(p.phi_min),
            phi_max: c(p.phi_max),
        })
    }

    /// The parameters this plant was built from.
    pub const fn params(&self) -> &Params {
        &self.params
    }

    /// The state at rest at (ψ, φ) with the motors at the trim speeds that hold it there.
    pub fn trimmed_state(&self, psi: f64, phi: f64) -> PlantState<T> {
        let (u1, u2) = self.params.trim(psi);
        let mut x = PlantState::<T>::zeros();
        x[PSI] = convert(psi.clamp(self.params.psi_min, self.params.psi_max));
        x[PHI] = convert(phi.clamp(self.params.phi_min, self.params.phi_max));
        x[X1] = convert(u1);
        x[W1] = convert(u1);
        x[X2] = convert(u2);
        x[W2] = convert(u2);
        x[XR] = convert(u1);
        x
    }

    /// The state at rest on the lower elevation stop, motors off, at azimuth `phi`.
    pub fn resting_state(&self, phi: f64) -> PlantState<T> {
        let mut x = PlantState::<T>::zeros();
        x[PSI] = self.psi_min;
        x[PHI] = convert(phi.clamp(self.params.phi_min, self.params.phi_max));
        x
    }

    /// Saturates the inputs to ±u_max; a non-finite input becomes 0 (motor off).
    pub fn saturate(&self, u: [T; 2]) -> Applied<T> {
        let mut out = Applied {
            u,
            saturated: [false; 2],
        };
        for ((ui, sat), v) in out.u.iter_mut().zip(&mut out.saturated).zip(u) {
            (*ui, *sat) = if !v.is_finite() {
                (T::zero(), true)
            } else if v > self.u_max {
                (self.u_max, true)
            } else if v < -self.u_max {
                (-self.u_max, true)
            } else {
                (v, false)
            };
        }
        out
    }

    /// Right-hand side ẋ = f(x, u, d) for already saturated inputs `u` (MU) and disturbances
    /// `d` = (d_ψ, d_φ) in rad/s².
    pub fn derivatives(&self, x: &PlantState<T>, u: [T; 2], d: [T; 2]) -> PlantState<T> {
        let (psi, psi_dot, phi_dot) = (x[PSI], x[PSI_DOT], x[PHI_DOT]);
        let (w1, w2) = (x[W1], x[W2]);
        let (s, c) = psi.sin_cos();
        let one = T::one();
        let sgn = |v: T| {
            let r = v * self.inv_band;
            if r > one {
                one
            } else if r < -one {
                -one
            } else {
                r
            }
        };
        // Elevation, eqs (1)–(5) with θ = ψ + π/2.
        let tau1 = self.a1 * w1 * w1.abs() + self.b1 * w1;
        let tau_cf = -self.c_cf * phi_dot * phi_dot * s * c;
        let tau_f1 = self.c_psi * sgn(psi_dot) + self.b_psi * psi_dot;
        let tau_m = self.mgl * c;
        let tau_g = -self.k_g * phi_dot * w1 * s;
        let psi_dd = (tau1 + tau_cf - tau_f1 - tau_m + tau_g) * self.inv_a_psi + d[0];
        // Azimuth, eqs (6)–(8) and the reaction torque (11).
        let tau2 = self.a2 * w2 * w2.abs() + self.b2 * w2;
        let tau_f2 = self.c_phi * sgn(phi_dot) + self.b_phi * phi_dot;
        let tau_r = self.k_r * (x[XR] + self.tz_over_tp * (u[0] - x[XR]));
        let a_phi = self.a_psi * c;
        let phi_dd = (tau2 - tau_f2 - tau_r) / a_phi + d[1];
        let mut dx = PlantState::<T>::zeros();
        dx[PSI] = psi_dot;
        dx[PSI_DOT] = psi_dd;
        dx[PHI] = phi_dot;
        dx[PHI_DOT] = phi_dd;
        dx[X1] = (u[0] - x[X1]) * self.inv_t1;
        dx[W1] = (x[X1] - w1) * self.inv_t1;
        dx[X2] = (u[1] - x[X2]) * self.inv_t2;
        dx[W2] = (x[X2] - w2) * self.inv_t2;
        dx[XR] = (u[0] - x[XR]) * self.inv_tp;
        dx
    }

    /// One RK4 step of `dt` seconds with inputs `u` (MU, saturated here) and constant
    /// disturbances `d` (rad/s²) held over the step; then the hard stops.
    ///
    /// Total: non-finite inputs or disturbances are replaced by 0, a non-positive or non-finite
    /// `dt` leaves the state unchanged, and a step whose result would not be finite is refused
    /// (the state is kept). Returns what was applied.
    pub fn step(&self, x: &mut PlantState<T>, u: [T; 2], d: [T; 2], dt: T) -> Applied<T> {
        let d = [clean_disturbance(d[0]), clean_disturbance(d[1])];
        self.step_with(x, u, T::zero(), dt, |_| d)
    }

    /// As [`Plant::step`], with disturbances evaluated at each RK4 stage's time: `dist(t)` for
    /// t ∈ {t₀, t₀ + dt/2, t₀ + dt}.
    pub fn step_with<D>(
        &self,
        x: &mut PlantState<T>,
        u: [T; 2],
        t0: T,
        dt: T,
        dist: D,
    ) -> Applied<T>
    where
        D: Fn(T) -> [T; 2],
    {
        let applied = self.saturate(u);
        if dt.partial_cmp(&T::zero()) != Some(core::cmp::Ordering::Greater)
            || !dt.is_finite()
            || !x.iter().all(|v| v.is_finite())
        {
            return applied;
        }
        let next = rk4_step(
            |t, s| {
                let d = dist(t);
                self.derivatives(
                    s,
                    applied.u,
                    [clean_disturbance(d[0]), clean_disturbance(d[1])],
                )
            },
            t0,
            x,
            dt,
        );
        if next.iter().all(|v| v.is_finite()) {
            *x = next;
            self.apply_stops(x);
        }
        applied
    }

    /// Inelastic hard stops: an angle past its stop is put on it, and its rate zeroed if it
    /// points further in. Motor states are kept inside ±u_max.
    pub fn apply_stops(&self, x: &mut PlantState<T>) {
        stop(x, PSI, PSI_DOT, self.psi_min, self.psi_max);
        stop(x, PHI, PHI_DOT, self.phi_min, self.phi_max);
        for i in [X1, W1, X2, W2, XR] {
            x[i] = x[i].clamp(-self.u_max, self.u_max);
        }
    }
}

fn clean_disturbance<T: RealField + Copy>(d: T) -> T {
    let lim: T = convert(MAX_DISTURBANCE);
    if !d.is_finite() {
        T::zero()
    } else {
        d.clamp(-lim, lim)
    }
}

fn stop<T: RealField + Copy>(x: &mut PlantState<T>, q: usize, v: usize, lo: T, hi: T) {
    if x[q] >= hi {
        x[q] = hi;
        if x[v] > T::zero() {
            x[v] = T::zero();
        }
    } else if x[q] <= lo {
        x[q] = lo;
        if x[v] < T::zero() {
            x[v] = T::zero();
        }
    }
}

//! Classical fixed-step fourth-order Runge–Kutta over nalgebra static vectors.

use nalgebra::{RealField, SVector};

/// One RK4 step of ẋ = f(t, x) from `(t, x)` over `dt`.
///
/// Generic over the state size and the real type, usable for any small ODE. Allocation-free;
/// the state lives on the stack.
///
/// ```
/// use ce150_core::rk4::rk4_step;
/// use nalgebra::Vector1;
/// // ẋ = −x from x = 1: after 1 s, e⁻¹ to RK4 accuracy.
/// let mut x = Vector1::new(1.0f64);
/// for i in 0..100 { x = rk4_step(|_, x| -x, f64::from(i) * 0.01, &x, 0.01); }
/// assert!((x[0] - (-1.0f64).exp()).abs() < 1e-9);
/// ```
#[inline]
pub fn rk4_step<T, const N: usize, F>(f: F, t: T, x: &SVector<T, N>, dt: T) -> SVector<T, N>
where
    T: RealField + Copy,
    F: Fn(T, &SVector<T, N>) -> SVector<T, N>,
{
    let two = T::one() + T::one();
    let half = dt / two;
    let k1 = f(t, x);
    let k2 = f(t + half, &(x + k1 * half));
    let k3 = f(t + half, &(x + k2 * half));
    let k4 = f(t + dt, &(x + k3 * dt));
    x + (k1 + (k2 + k3) * two + k4) * (dt / (two * (two + T::one())))
}

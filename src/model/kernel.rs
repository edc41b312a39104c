//! SPH kernels with support 2h (docs/model.md 2.1): the cubic B-spline (default; the MCE-vs-h curve
//! depends on it) and the Wendland C2 kernel as the alternative. Both are normalised in 3-D so
//! that the integral of W over space is 1.

use crate::model::params::KernelKind;
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kernel {
    pub kind: KernelKind,
}

impl Kernel {
    pub fn new(kind: KernelKind) -> Self {
        Kernel { kind }
    }

    /// Support radius as a multiple of h.
    pub const SUPPORT: f64 = 2.0;

    /// W(r, h) in 1/m^3.
    #[inline(always)]
    pub fn w(&self, r: f64, h: f64) -> f64 {
        self.w_inv(r, 1.0 / h)
    }

    /// dW/dr(r, h) in 1/m^4 (<= 0). The gradient is grad_i W_ij = dW/dr(r_ij) x_ij / r_ij.
    #[inline(always)]
    pub fn dw(&self, r: f64, h: f64) -> f64 {
        self.dw_inv(r, 1.0 / h)
    }

    /// W with 1/h given (hot loops compute the reciprocal once). Branch-free: the cubic spline
    /// is 0.25 (2-q)_+^3 - (1-q)_+^3, which equals 1 - 1.5 q^2 + 0.75 q^3 on [0, 1).
    #[inline(always)]
    pub fn w_inv(&self, r: f64, inv_h: f64) -> f64 {
        let q = r * inv_h;
        let a3 = inv_h * inv_h * inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                let t = (2.0 - q).max(0.0);
                let u = (1.0 - q).max(0.0);
                a3 * (1.0 / PI) * (0.25 * t * t * t - u * u * u)
            }
            // alpha = 21/(16 pi h^3); (1 - q/2)^4 (2q + 1) on [0,2).
            KernelKind::Wendland => {
                let t = (1.0 - 0.5 * q).max(0.0);
                let t2 = t * t;
                a3 * (21.0 / (16.0 * PI)) * t2 * t2 * (2.0 * q + 1.0)
            }
        }
    }

    /// (1/r) dW/dr with 1/h given [1/m^5]: the factor of x_ij in grad_i W_ij. Branch-free, and
    /// finite at r = 0 (where the gradient itself vanishes).
    #[inline(always)]
    pub fn dw_over_r(&self, r: f64, inv_h: f64) -> f64 {
        let q = r * inv_h;
        let a5 = inv_h * inv_h * inv_h * inv_h * inv_h;
        match self.kind {
            // d/dq [0.25 t^3 - u^3] = 3 u^2 - 0.75 t^2 = -3q + 2.25q^2 on [0, 1)
            KernelKind::CubicSpline => {
                let t = (2.0 - q).max(0.0);
                let u = (1.0 - q).max(0.0);
                a5 * (1.0 / PI) * (3.0 * u * u - 0.75 * t * t) / q.max(1e-12)
            }
            KernelKind::Wendland => {
                let t = (1.0 - 0.5 * q).max(0.0);
                a5 * (21.0 / (16.0 * PI)) * (-5.0 * t * t * t)
            }
        }
    }

    /// dW/dr with 1/h given.
    #[inline(always)]
    pub fn dw_inv(&self, r: f64, inv_h: f64) -> f64 {
        let q = r * inv_h;
        let a4 = inv_h * inv_h * inv_h * inv_h;
        match self.kind {
            KernelKind::CubicSpline => {
                let a = a4 * (1.0 / PI);
                if q < 1.0 {
                    a * (-3.0 * q + 2.25 * q * q)
                } else if q < 2.0 {
                    let t = 2.0 - q;
                    a * (-0.75 * t * t)
                } else {
                    0.0
                }
            }
            // d/dq [(1-q/2)^4 (2q+1)] = -5 q (1 - q/2)^3.
            KernelKind::Wendland => {
                if q < 2.0 {
                    let a = a4 * (21.0 / (16.0 * PI));
                    let t = 1.0 - 0.5 * q;
                    a * (-5.0 * q * t * t * t)
                } else {
                    0.0
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    const KINDS: [KernelKind; 2] = [KernelKind::CubicSpline, KernelKind::Wendland];

    /// Midpoint sums over a fine lattice spanning the support.
    fn moments(k: Kernel, h: f64, n: i32, offset: DVec3) -> (f64, DVec3, f64) {
        let dx = 4.0 * h / n as f64;
        let (mut m0, mut m1, mut mxx) = (0.0, DVec3::ZERO, 0.0);
        for i in 0..n {
            for j in 0..n {
                for l in 0..n {
                    let p = DVec3::new(
                        (i as f64 + 0.5) * dx - 2.0 * h,
                        (j as f64 + 0.5) * dx - 2.0 * h,
                        (l as f64 + 0.5) * dx - 2.0 * h,
                    ) + offset;
                    let r = p.length();
                    m0 += k.w(r, h) * dx * dx * dx;
                    if r > 0.0 {
                        let g = k.dw(r, h) * p / r;
                        m1 += g * dx * dx * dx;
                        // integral of x d/dx W = -integral of W = -1
                        mxx += p.x * g.x * dx * dx * dx;
                    }
                }
            }
        }
        (m0, m1, mxx)
    }

    #[test]
    fn integral_of_w_is_one_and_of_grad_w_is_zero() {
        let h = 6.8e-6;
        for kind in KINDS {
            let k = Kernel::new(kind);
            let (m0, m1, mxx) = moments(k, h, 80, DVec3::new(0.013, 0.007, 0.003) * h);
            assert!((m0 - 1.0).abs() < 1e-3, "{kind}: integral W = {m0}");
            assert!(m1.length() * h < 1e-3, "{kind}: integral grad W = {m1}");
            assert!((mxx + 1.0).abs() < 2e-3, "{kind}: integral x dW/dx = {mxx}");
        }
    }

    #[test]
    fn derivative_matches_finite_differences_and_is_continuous() {
        let h = 1.3;
        for kind in KINDS {
            let k = Kernel::new(kind);
            for i in 1..400 {
                let r = i as f64 * 0.005 * h;
                let e = 1e-6 * h;
                let fd = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
                assert!(
                    (fd - k.dw(r, h)).abs() < 1e-6,
                    "{kind} r={r}: {fd} vs {}",
                    k.dw(r, h)
                );
            }
            // continuity at q = 1 and q = 2
            for q in [1.0, 2.0] {
                let (a, b) = (q * h - 1e-9, q * h + 1e-9);
                assert!((k.w(a, h) - k.w(b, h)).abs() < 1e-7);
                assert!((k.dw(a, h) - k.dw(b, h)).abs() < 1e-7);
            }
            for i in 1..400 {
                let r = i as f64 * 0.005 * h;
                let a = k.dw_over_r(r, 1.0 / h);
                assert!((a * r - k.dw(r, h)).abs() < 1e-12 * k.dw(0.5 * h, h).abs());
            }
            assert_eq!(k.w(2.0 * h, h), 0.0);
            assert!(k.dw(0.5 * h, h) < 0.0);
        }
    }
}

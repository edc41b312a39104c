//! The per-bond multiplier xi of the rest-length contraction, l0 (1 - min(0.8, beta (1 - X/X0) xi))
//! (docs/model.md 0.7). A uniform contraction leaves the wall stress-free, so it shrinks a smooth
//! sphere and never wrinkles; a heterogeneous one folds the wall once the fluid goes slack.
//!
//! - correlated (default): per wall vertex, Gaussian white noise smoothed with a Gaussian kernel
//!   exp(-d^2 / (2 l^2)) of length l = `wc-correlation` (in metres, so the fold size does not
//!   depend on the resolution), standardised, and mapped to a lognormal of mean 1 and relative
//!   standard deviation sigma = `wc-spread`: xi = exp(s z - s^2/2), s^2 = ln(1 + sigma^2).
//!   sigma = 0 gives xi = 1 exactly (the uniform ablation).
//! - patchy: `wc-patches` caps of geodesic radius l around seeded directions, where xi =
//!   `wc-patch-factor`, 1 elsewhere.
//!
//! A bond's multiplier is the mean of its two vertices', renormalised so that the l0-weighted mean
//! over the cell's bonds is 1 (the mean contraction is beta (1 - X/X0) whatever the pattern).

use crate::model::params::WcField;
use crate::model::rng::SplitMix64;
use glam::DVec3;

#[derive(Clone, Copy, Debug)]
pub struct FieldSpec {
    pub field: WcField,
    pub spread: f64,
    /// Correlation length / cap radius [m].
    pub length: f64,
    pub seed: u64,
    pub patches: usize,
    pub patch_factor: f64,
}

impl FieldSpec {
    /// Whether the multiplier varies over the wall.
    pub fn heterogeneous(&self) -> bool {
        match self.field {
            WcField::Correlated => self.spread > 0.0,
            WcField::Patchy => self.patches > 0 && self.patch_factor != 1.0,
        }
    }

    /// Per-vertex multipliers of one cell whose vertices are `x` around `centre`; `cell` picks
    /// the cell's own random stream.
    pub fn vertex_field(&self, x: &[DVec3], centre: DVec3, cell: u64) -> Vec<f64> {
        let mut rng = SplitMix64::new(
            self.seed
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(cell),
        );
        if !self.heterogeneous() {
            return vec![1.0; x.len()];
        }
        match self.field {
            WcField::Correlated => {
                let noise: Vec<f64> = x.iter().map(|_| rng.normal()).collect();
                let inv2l2 = 1.0 / (2.0 * self.length * self.length);
                let smooth: Vec<f64> = x
                    .iter()
                    .map(|a| {
                        x.iter()
                            .zip(&noise)
                            .map(|(b, z)| z * (-(*a - *b).length_squared() * inv2l2).exp())
                            .sum()
                    })
                    .collect();
                let n = smooth.len() as f64;
                let mean = smooth.iter().sum::<f64>() / n;
                let var = smooth.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / n;
                let sd = var.sqrt().max(f64::MIN_POSITIVE);
                let s2 = (1.0 + self.spread * self.spread).ln();
                let s = s2.sqrt();
                smooth
                    .iter()
                    .map(|v| (s * (v - mean) / sd - 0.5 * s2).exp())
                    .collect()
            }
            WcField::Patchy => {
                let dirs: Vec<DVec3> = (0..self.patches)
                    .map(|_| {
                        DVec3::new(rng.normal(), rng.normal(), rng.normal()).normalize_or(DVec3::Z)
                    })
                    .collect();
                x.iter()
                    .map(|p| {
                        let r = *p - centre;
                        let radius = r.length();
                        let u = r / radius;
                        let inside = dirs
                            .iter()
                            .any(|d| radius * u.dot(*d).clamp(-1.0, 1.0).acos() < self.length);
                        if inside { self.patch_factor } else { 1.0 }
                    })
                    .collect()
            }
        }
    }
}

/// Bond multipliers from vertex multipliers: the mean of the two ends, renormalised to an
/// l0-weighted mean of 1.
pub fn bond_field(vertex: &[f64], bonds: &[[u32; 2]], l0: &[f64], offset: u32) -> Vec<f64> {
    let raw: Vec<f64> = bonds
        .iter()
        .map(|[a, b]| 0.5 * (vertex[(a - offset) as usize] + vertex[(b - offset) as usize]))
        .collect();
    let weighted: f64 = raw.iter().zip(l0).map(|(x, l)| x * l).sum();
    let total: f64 = l0.iter().sum();
    let norm = total / weighted;
    raw.iter().map(|x| x * norm).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Mesh;

    fn spec(field: WcField, spread: f64) -> FieldSpec {
        FieldSpec {
            field,
            spread,
            length: 25e-6,
            seed: 3,
            patches: 6,
            patch_factor: 3.0,
        }
    }

    #[test]
    fn the_correlated_field_has_the_asked_spread_mean_and_correlation() {
        let mesh = Mesh::fibonacci_sphere(2067, 75e-6);
        let v = spec(WcField::Correlated, 0.5).vertex_field(&mesh.vertices, DVec3::ZERO, 0);
        let n = v.len() as f64;
        let mean = v.iter().sum::<f64>() / n;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
        // a lognormal of mean 1 and relative sd 0.5, up to the sampling of ~20 correlated patches
        assert!((mean - 1.0).abs() < 0.15, "mean {mean}");
        assert!((sd / mean - 0.5).abs() < 0.2, "relative sd {}", sd / mean);
        assert!(v.iter().all(|x| *x > 0.0));
        // correlated: bonded vertices (6 um apart) agree far better than random pairs
        let adj: f64 = mesh
            .bonds
            .iter()
            .map(|[a, b]| (v[*a as usize] - v[*b as usize]).abs())
            .sum::<f64>()
            / mesh.bonds.len() as f64;
        let far: f64 = (0..1000)
            .map(|i| (v[i] - v[(i * 7 + 1000) % v.len()]).abs())
            .sum::<f64>()
            / 1000.0;
        assert!(adj < 0.3 * far, "bonded {adj} vs random {far}");
        // the bond field's l0-weighted mean is 1
        let l0 = mesh.bond_lengths();
        let b = bond_field(&v, &mesh.bonds, &l0, 0);
        let wmean = b.iter().zip(&l0).map(|(x, l)| x * l).sum::<f64>() / l0.iter().sum::<f64>();
        assert!((wmean - 1.0).abs() < 1e-12);
    }

    #[test]
    fn zero_spread_is_uniform_and_patches_contract_more() {
        let mesh = Mesh::fibonacci_sphere(500, 75e-6);
        let l0 = mesh.bond_lengths();
        let u = spec(WcField::Correlated, 0.0).vertex_field(&mesh.vertices, DVec3::ZERO, 0);
        assert!(
            bond_field(&u, &mesh.bonds, &l0, 0)
                .iter()
                .all(|x| *x == 1.0)
        );
        let p = spec(WcField::Patchy, 0.0).vertex_field(&mesh.vertices, DVec3::ZERO, 0);
        let inside = p.iter().filter(|x| **x == 3.0).count();
        // six caps of 25 um on a 75 um sphere: 1 - cos(1/3) = 5.5 % of the area each, some overlap
        let frac = inside as f64 / p.len() as f64;
        assert!(frac > 0.1 && frac < 0.35, "cap fraction {frac}");
        assert!(p.iter().all(|x| *x == 1.0 || *x == 3.0));
    }
}

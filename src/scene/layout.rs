//! The scenes a run can simulate and where each puts its cells. A scene owns its layout: two
//! scenes of the same cell count would be two variants here, not a guess from the count.

use crate::named::named_enum;
use glam::DVec3;

named_enum! {
    /// What a run simulates.
    pub enum Scene {
        /// One cell at the origin.
        Single = "single",
        /// Two cells along x, the pectin gap apart.
        Pair = "pair",
        /// Four cells on a 2 x 2 square in the xy plane (docs/model.md 2.16).
        Quad = "quad",
    }
}

impl Scene {
    /// The cell centres, neighbouring centres `spacing` apart (2 R0 + t_p: walls the pectin gap
    /// apart).
    pub fn centres(self, spacing: f64) -> Vec<DVec3> {
        let h = 0.5 * spacing;
        match self {
            Scene::Single => vec![DVec3::ZERO],
            Scene::Pair => vec![DVec3::new(-h, 0.0, 0.0), DVec3::new(h, 0.0, 0.0)],
            Scene::Quad => vec![
                DVec3::new(-h, -h, 0.0),
                DVec3::new(h, -h, 0.0),
                DVec3::new(-h, h, 0.0),
                DVec3::new(h, h, 0.0),
            ],
        }
    }

    pub fn n_cells(self) -> usize {
        match self {
            Scene::Single => 1,
            Scene::Pair => 2,
            Scene::Quad => 4,
        }
    }

    /// The scene of `n` cells (`harness bench cell --cells N`), if there is one.
    pub fn of_cells(n: usize) -> Result<Scene, String> {
        Scene::ALL
            .iter()
            .copied()
            .find(|s| s.n_cells() == n)
            .ok_or_else(|| {
                let counts: Vec<String> =
                    Scene::ALL.iter().map(|s| s.n_cells().to_string()).collect();
                format!(
                    "cells: no scene has {n} cells (the scenes have {})",
                    counts.join(", ")
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbouring_centres_are_the_spacing_apart() {
        let d = 158e-6;
        for s in Scene::ALL {
            let c = s.centres(d);
            assert_eq!(c.len(), s.n_cells());
            assert_eq!(Scene::of_cells(c.len()).unwrap(), *s);
            // every cell has a neighbour exactly `d` away, and none closer
            for (i, a) in c.iter().enumerate() {
                let nearest = c
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .map(|(_, b)| (*a - *b).length())
                    .fold(f64::INFINITY, f64::min);
                if c.len() > 1 {
                    assert!((nearest - d).abs() < 1e-18, "{s}: {nearest}");
                }
            }
        }
        assert!(Scene::of_cells(3).is_err());
    }
}

//! Pectin pair selection (docs/model.md 2.10): at t = 0 every pair of wall particles of different
//! cells within d_pair = t_p + `pectin-pair-range` mean edges is a candidate, and the candidates
//! are taken nearest first, each particle with at most one partner. Checked against a brute-force
//! oracle that states the rule directly (take the closest pair of free particles of different
//! cells, repeat), on seeded random clouds and on the built pair scene, whose springs start
//! unloaded.

use crate::common::small_params;
use cellsph::model::forces::pectin_spring::{PectinSpring, pectin_pairs};
use cellsph::model::forces::{ForceTerm, Forces};
use cellsph::model::rng::SplitMix64;
use cellsph::scene::{self, Scene};
use glam::DVec3;

/// The rule as stated, by brute force: while some pair (j, k) of free particles of different
/// cells lies within `d_pair`, pair the closest such and mark both taken. Returns (j, k, r) with
/// j < k, in the order taken.
fn oracle(x: &[DVec3], cell: &[u32], d_pair: f64) -> Vec<(u32, u32, f64)> {
    let mut free = vec![true; x.len()];
    let mut out = Vec::new();
    loop {
        let mut best: Option<(f64, usize, usize)> = None;
        for j in 0..x.len() {
            for k in j + 1..x.len() {
                if !free[j] || !free[k] || cell[j] == cell[k] {
                    continue;
                }
                let r = (x[j] - x[k]).length();
                if r <= d_pair && best.is_none_or(|b| r < b.0) {
                    best = Some((r, j, k));
                }
            }
        }
        let Some((r, j, k)) = best else {
            return out;
        };
        free[j] = false;
        free[k] = false;
        out.push((j as u32, k as u32, r));
    }
}

/// `n` points per cell, uniform in balls of radius 1 whose centres lie `spacing` apart on a line
/// (cells 0, 1, 2, ...), or with `interleaved` one ball whose points get random cells.
fn cloud(
    seed: u64,
    cells: usize,
    n: usize,
    spacing: f64,
    interleaved: bool,
) -> (Vec<DVec3>, Vec<u32>) {
    let mut rng = SplitMix64::new(seed);
    let mut x = Vec::new();
    let mut cell = Vec::new();
    for c in 0..cells {
        for _ in 0..n {
            let p = loop {
                let p = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - 1.0;
                if p.length() <= 1.0 {
                    break p;
                }
            };
            if interleaved {
                x.push(p);
                cell.push((rng.next_u64() % cells as u64) as u32);
            } else {
                x.push(p + DVec3::X * spacing * c as f64);
                cell.push(c as u32);
            }
        }
    }
    (x, cell)
}

/// The pairs as a sorted set of (j, k) with j < k.
fn pair_set(pairs: &[(u32, u32, f64)]) -> Vec<(u32, u32)> {
    let mut s: Vec<(u32, u32)> = pairs
        .iter()
        .map(|&(j, k, _)| (j.min(k), j.max(k)))
        .collect();
    s.sort_unstable();
    s
}

#[test]
fn pectin_pairs_are_the_greedy_nearest_first_matching_across_cells() {
    let mut checked = 0;
    for seed in 1..=6u64 {
        for (cells, interleaved) in [(2, false), (3, false), (2, true), (3, true)] {
            // balls 1.0 apart, overlapping: cross-cell pairs at every distance from 0 to d_pair
            let (x, cell) = cloud(seed, cells, 150, 1.0, interleaved);
            for d_pair in [0.15, 0.4] {
                let got = pectin_pairs(&x, &cell, d_pair);
                let want = oracle(&x, &cell, d_pair);
                assert!(
                    want.len() >= 5,
                    "seed {seed}, {cells} cells, d {d_pair}: only {} pairs, the test would be weak",
                    want.len()
                );
                assert_eq!(
                    pair_set(&got),
                    pair_set(&want),
                    "seed {seed}, {cells} cells (interleaved {interleaved}), d_pair {d_pair}"
                );
                for &(j, k, r) in &got {
                    let (j, k) = (j as usize, k as usize);
                    assert_ne!(cell[j], cell[k]);
                    assert!(r <= d_pair);
                    assert_eq!(
                        r,
                        (x[j] - x[k]).length(),
                        "the pair's rest gap is its distance"
                    );
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 48);
}

#[test]
fn the_pair_scene_pairs_by_the_rule_and_its_springs_start_unloaded() {
    let p = small_params(200, 250);
    let built = scene::aggregate(&p, Scene::Pair).expect("valid scene");
    let mut s = built.system;
    let (x, cell) = (s.state.wall.x.clone(), s.state.wall.cell.clone());
    // d_pair = t_p + pectin-pair-range x the mean wall edge, measured here on cell 0's mesh
    let mean_edge = {
        let bonds: Vec<_> = s
            .topo
            .bonds
            .iter()
            .filter(|b| cell[b[0] as usize] == 0)
            .collect();
        bonds
            .iter()
            .map(|&&[a, b]| (x[a as usize] - x[b as usize]).length())
            .sum::<f64>()
            / bonds.len() as f64
    };
    let d_pair = p.pectin_gap_m + p.pectin_pair_range_edges * mean_edge;
    let want = oracle(&x, &cell, d_pair);
    assert!(want.len() >= 5, "{} pairs", want.len());
    assert_eq!(built.pectin_pairs, want.len());
    let term = |s: &cellsph::model::system::System| {
        s.terms
            .iter()
            .position(|t| t.name() == "pectin_spring")
            .expect("pectin springs built")
    };
    let forces = |s: &cellsph::model::system::System, t: &dyn ForceTerm| {
        let mut f = Forces::zeros(s.state.n_wall(), s.state.n_fluid());
        t.add_forces(&s.ctx(), &mut f);
        f.wall
    };
    // t = 0: every spring at its rest gap, no force and no energy
    let i = term(&s);
    let f0 = forces(&s, s.terms[i].as_ref());
    assert!(
        f0.iter().all(|f| *f == DVec3::ZERO),
        "a spring is loaded at t = 0"
    );
    assert_eq!(s.terms[i].energy(&s.ctx()), Some(0.0));
    // moved apart, the scene's springs pull exactly as springs on the oracle's pairs would
    let c1 = s.state.cells[1].wall.clone();
    for k in c1 {
        s.state.wall.x[k] += DVec3::new(1e-6, 0.3e-6, -0.2e-6);
    }
    let got = forces(&s, s.terms[i].as_ref());
    let reference = PectinSpring::new(p.pectin_stiffness_n_per_m, s.state.n_wall(), &want);
    let expected = forces(&s, &reference);
    let scale = expected.iter().map(|f| f.length()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for (k, (a, b)) in got.iter().zip(&expected).enumerate() {
        assert!(
            (*a - *b).length() <= 1e-12 * scale,
            "wall particle {k}: {a} vs {b}"
        );
    }
}

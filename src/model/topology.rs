//! The wall network's fixed data: bonds with rest lengths, triangles, dihedrals with their rest
//! angles, vertex adjacency, and the per-bond contraction multiplier. Built once from the initial
//! mesh (indices are global wall-particle indices, so several cells share one topology).

use crate::model::forces::wall_bending::dihedral_angle;
use crate::model::geometry::{Adjacency, Mesh};
use glam::DVec3;

#[derive(Clone, Debug, Default)]
pub struct WallTopology {
    pub bonds: Vec<[u32; 2]>,
    /// Rest length of each bond = its initial length [m].
    pub l0: Vec<f64>,
    pub triangles: Vec<[u32; 3]>,
    pub dihedrals: Vec<[u32; 4]>,
    /// Rest dihedral angle of each dihedral = its initial angle [rad].
    pub phi0: Vec<f64>,
    pub adjacency: Adjacency,
    /// Contraction multiplier xi of each bond (1 = uniform contraction).
    pub wc_xi: Vec<f64>,
    /// Triangles of each cell, as index ranges into `triangles`.
    pub cell_triangles: Vec<std::ops::Range<usize>>,
    /// For each wall particle, the slots 4 d + s where it is vertex s of dihedral d (ascending),
    /// so per-dihedral gradients can be gathered per particle in a fixed order.
    pub dihedral_slots: crate::model::neighbours::PairList,
}

impl WallTopology {
    /// The topology of one mesh whose vertices are wall particles `offset..`.
    pub fn from_mesh(mesh: &Mesh, positions: &[DVec3]) -> WallTopology {
        let mut t = WallTopology::default();
        t.append(mesh, 0, positions);
        t
    }

    /// Appends a cell's mesh whose vertex 0 is wall particle `offset`.
    pub fn append(&mut self, mesh: &Mesh, offset: u32, positions: &[DVec3]) {
        let first_tri = self.triangles.len();
        for &[a, b] in &mesh.bonds {
            let (a, b) = (a + offset, b + offset);
            self.bonds.push([a, b]);
            self.l0
                .push((positions[a as usize] - positions[b as usize]).length());
            self.wc_xi.push(1.0);
        }
        self.triangles
            .extend(mesh.triangles.iter().map(|t| t.map(|i| i + offset)));
        for d in &mesh.dihedrals {
            let d = d.map(|i| i + offset);
            let p = d.map(|i| positions[i as usize]);
            self.dihedrals.push(d);
            self.phi0.push(dihedral_angle(p[0], p[1], p[2], p[3]));
        }
        self.cell_triangles.push(first_tri..self.triangles.len());
        let combined = Mesh {
            vertices: positions.to_vec(),
            triangles: vec![],
            bonds: self.bonds.clone(),
            dihedrals: vec![],
        };
        self.adjacency = combined.adjacency();
        self.dihedral_slots = dihedral_slots(&self.dihedrals, positions.len());
    }

    /// Largest eigenvalue of the bond-graph Laplacian (power iteration): it sets the spring and
    /// damping time-step limits (docs/model.md 0.5 item 3, 2.14).
    pub fn laplacian_lambda_max(&self, n: usize) -> f64 {
        if n == 0 || self.bonds.is_empty() {
            return 0.0;
        }
        let mut v: Vec<f64> = (0..n)
            .map(|i| if i % 2 == 0 { 1.0 } else { -0.7 })
            .collect();
        let mut lambda = 0.0;
        for _ in 0..300 {
            let mut w = vec![0.0; n];
            for &[a, b] in &self.bonds {
                let d = v[a as usize] - v[b as usize];
                w[a as usize] += d;
                w[b as usize] -= d;
            }
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            let vnorm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            lambda = norm / vnorm;
            if norm == 0.0 {
                break;
            }
            v = w.into_iter().map(|x| x / norm).collect();
        }
        lambda
    }
}

/// The slots of each of `n` particles in the flattened (dihedral, vertex) array.
fn dihedral_slots(dihedrals: &[[u32; 4]], n: usize) -> crate::model::neighbours::PairList {
    let flat = crate::model::neighbours::PairList {
        offsets: (0..=dihedrals.len() as u32).map(|d| 4 * d).collect(),
        idx: dihedrals.iter().flatten().copied().collect(),
    };
    // the transpose lists, for each particle, the dihedrals holding it; the entry map gives
    // the slot within the flattened array
    let (t, entry) = flat.transpose_with_entries(n);
    crate::model::neighbours::PairList {
        offsets: t.offsets,
        idx: entry,
    }
}

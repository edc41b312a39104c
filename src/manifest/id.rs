//! Canonical run ids: a hash of the fully resolved run (every parameter with defaults filled
//! in, SI units, floats in Rust's shortest round-trip exponent form, so 6.8, 6.80 and "6.8 um"
//! written as 6.8e-6 are one value), the scene, protocol, material and recording, plus a schema
//! version. A changed parameter is a new run; an unchanged one is never simulated again.

use super::spec::{Material, Protocol, Recording};
use crate::model::params::Params;
use crate::scene::Scene;

/// Bumped whenever the meaning of a record or of a parameter changes.
pub const SCHEMA_VERSION: u32 = 1;

/// The canonical text the id hashes (kept for provenance and debugging).
pub fn canonical(
    scene: Scene,
    protocol: Protocol,
    material: Material,
    p: &Params,
    rec: &Recording,
) -> String {
    let mut s = format!(
        "cellsph-run schema={SCHEMA_VERSION}\nscene={}\nprotocol={}\nmaterial={material}\n",
        scene.name(),
        protocol.name()
    );
    for (k, v) in p.entries() {
        s.push_str(&format!("{k}={v}\n"));
    }
    s.push_str(&format!(
        "recording={}\n",
        serde_json::to_string(rec).expect("recording serialises")
    ));
    s
}

/// The run id: the first 16 hex digits of the BLAKE3 hash of the canonical text.
pub fn run_id(
    scene: Scene,
    protocol: Protocol,
    material: Material,
    p: &Params,
    rec: &Recording,
) -> String {
    let h = blake3::hash(canonical(scene, protocol, material, p, rec).as_bytes());
    h.to_hex()[..16].to_string()
}

//! Canonical run ids: a hash of the fully resolved run (every parameter with defaults filled
//! in, SI units, floats in Rust's shortest round-trip exponent form, so 6.8, 6.80 and "6.8 um"
//! written as 6.8e-6 are one value), the scene, protocol, material and recording, plus a schema
//! version. A changed parameter is a new run; an unchanged one is never simulated again.

use super::spec::{Material, Protocol, Recording};
use crate::model::params::Params;
use crate::scene::Scene;

/// Bumped whenever the meaning of a record or of a parameter changes.
pub const SCHEMA_VERSION: u32 = 1;

/// Parameters that change how a run is carried out but not a bit of its results, so not which
/// run it is: a run resumed from a checkpoint equals one never interrupted, whatever the
/// checkpoints' spacing (and ids recorded before the parameter existed stay valid).
pub const NOT_IN_ID: &[&str] = &["checkpoint-every"];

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
        if !NOT_IN_ID.contains(&k) {
            s.push_str(&format!("{k}={v}\n"));
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_checkpoint_spacing_is_not_part_of_the_id_and_a_result_changing_parameter_is() {
        let id = |p: &Params| {
            run_id(
                Scene::Single,
                Protocol::Drying,
                Material::apple(),
                p,
                &Recording::none(),
            )
        };
        let p = Params::default();
        let spaced = Params {
            checkpoint_every_s: 1e-6,
            ..p.clone()
        };
        let other = Params {
            dt_s: 3e-9,
            ..p.clone()
        };
        assert_eq!(id(&p), id(&spaced));
        assert_ne!(id(&p), id(&other));
        assert!(
            !canonical(
                Scene::Single,
                Protocol::Drying,
                Material::apple(),
                &p,
                &Recording::none()
            )
            .contains("checkpoint")
        );
    }
}

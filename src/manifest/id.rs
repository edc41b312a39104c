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

/// Parameters a drying run reads only once its fresh state is measured, so that runs differing
/// in these alone inflate to the same fresh state bit for bit (docs/outputs.md, "Shared fresh
/// states"), and the first to reach it lends it to the others (src/runner/fresh.rs):
/// - `wc-seed`: the contraction field multiplies the strain beta (1 - X/X0), which is zero until
///   the drying starts (wall_contraction.rs returns at X/X0 >= 1; the rest lengths of the hoop
///   force are l0 there, and the wall-wall term reads whether the field is heterogeneous, which
///   `wc-spread` says, not the seed);
/// - `dryness-states`, `drying-protocol`, `state-min-time`, `state-max-time`: read by the loop of
///   the dryness states alone (the state budgets are not among them: they bound the inflation too).
pub const FRESH_FREE: &[&str] = &[
    "wc-seed",
    "dryness-states",
    "drying-protocol",
    "state-min-time",
    "state-max-time",
];

/// The canonical text the id hashes (kept for provenance and debugging).
pub fn canonical(
    scene: Scene,
    protocol: Protocol,
    material: Material,
    p: &Params,
    rec: &Recording,
) -> String {
    canonical_without(scene, protocol, material, p, rec, &[])
}

/// The key of a drying run's fresh state: the hash of its canonical text without the
/// [`FRESH_FREE`] parameters, so runs with the same key share their fresh state; none for a run
/// that does not dry (it has no state after the fresh one to hand on).
pub fn fresh_key(
    scene: Scene,
    protocol: Protocol,
    material: Material,
    p: &Params,
    rec: &Recording,
) -> Option<String> {
    if protocol != Protocol::Drying || p.dryness_states.is_empty() {
        return None;
    }
    let text = canonical_without(scene, protocol, material, p, rec, FRESH_FREE);
    Some(format!(
        "fresh-{}",
        &blake3::hash(text.as_bytes()).to_hex()[..16]
    ))
}

fn canonical_without(
    scene: Scene,
    protocol: Protocol,
    material: Material,
    p: &Params,
    rec: &Recording,
    skip: &[&str],
) -> String {
    let mut s = format!(
        "cellsph-run schema={SCHEMA_VERSION}\nscene={}\nprotocol={}\nmaterial={material}\n",
        scene.name(),
        protocol.name()
    );
    for (k, v) in p.entries() {
        if !NOT_IN_ID.contains(&k) && !skip.contains(&k) {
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
    }

    #[test]
    fn runs_that_differ_in_what_the_drying_alone_reads_share_a_fresh_key_and_no_others() {
        let key = |p: &Params, protocol: Protocol| {
            fresh_key(
                Scene::Single,
                protocol,
                Material::apple(),
                p,
                &Recording::none(),
            )
        };
        let p = Params::default();
        let k = key(&p, Protocol::Drying).expect("a drying run has one");
        for free in [
            Params {
                wc_seed: 7,
                ..p.clone()
            },
            Params {
                dryness_states: vec![0.5],
                ..p.clone()
            },
            Params {
                state_max_time_s: 1e-6,
                ..p.clone()
            },
        ] {
            assert_eq!(key(&free, Protocol::Drying).as_ref(), Some(&k));
        }
        for bound in [
            Params {
                wc_spread: 0.0,
                ..p.clone()
            },
            Params {
                state_step_budget: 10,
                ..p.clone()
            },
            Params {
                drain_drive_pa: 1e5,
                ..p.clone()
            },
        ] {
            assert_ne!(key(&bound, Protocol::Drying).as_ref(), Some(&k));
        }
        // an inflation, or a drying run without a dryness state, has nothing to hand on
        assert_eq!(key(&p, Protocol::Inflation), None);
        let none = Params {
            dryness_states: vec![],
            ..p.clone()
        };
        assert_eq!(key(&none, Protocol::Drying), None);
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

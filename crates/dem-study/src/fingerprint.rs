//! What keys a run cache: [`RESULTS_REVISION`] and the [`fingerprint`] of a run
//! configuration together with the model defaults every run inherits. Run caches and
//! committed records live in folders named by it.

use serde::Serialize;

/// Revision of the results: bump it with any change that alters what the same settings
/// compute (a new genesis or contact algorithm, say). Changed defaults need no bump: the
/// [`fingerprint`] covers them.
pub const RESULTS_REVISION: u32 = 5;

/// The defaults every run inherits (genesis, Table 2, UCS and bending settings) and
/// [`RESULTS_REVISION`], as JSON.
fn model_defaults(revision: u32) -> String {
    let defaults = serde_json::json!({
        "revision": revision,
        "pack": dem_pack::PackSpec::default(),
        "material": dem_core::Material::table2(),
        "ucs": dem_tests::ucs::UcsConfig::default(),
        "adaptive": dem_tests::loading::AdaptiveLoading::RECOMMENDED,
        "adaptive_bending": dem_tests::loading::AdaptiveLoading::RECOMMENDED_BENDING,
        "bending": dem_tests::bending::BendConfig::default(),
    });
    defaults.to_string()
}

/// A short, stable fingerprint of a run configuration and of the model defaults (FNV-1a 64 of
/// their JSON): run caches are kept per fingerprint, so neither an edited study file nor a
/// new version with other defaults reuses runs made with other settings.
pub fn fingerprint<T: Serialize>(config: &T) -> String {
    fingerprint_at(config, RESULTS_REVISION)
}

/// The [`fingerprint`] that the same settings had under results revision `revision` (the
/// other model defaults as today's): where the records of an older revision live.
pub fn fingerprint_at<T: Serialize>(config: &T, revision: u32) -> String {
    let text = serde_json::to_string(config).unwrap_or_default() + &model_defaults(revision);
    format!("{:016x}", dem_core::files::fnv1a64(text.as_bytes()))
}

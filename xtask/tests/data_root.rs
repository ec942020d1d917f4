//! `CERAMDEM_ROOT` names the data root: a material file given relative to the root is found
//! there, not in the checkout; without the variable the same name is not found.

mod common;

use common::{ok, scratch, xtask};

#[test]
fn a_material_relative_to_the_data_root_is_read_from_there() {
    let root = scratch("data-root");
    let materials = root.join("studies/materials");
    std::fs::create_dir_all(&materials).unwrap();
    let checkout = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let set = std::fs::read_to_string(checkout.join("studies/materials/calibrated-f4.json")).unwrap();
    std::fs::write(materials.join("my-set.json"), set).unwrap();
    let out = root.join("out");
    let args = ["lab", "ucs", "--material", "studies/materials/my-set.json", "--resolution", "8", "--out"];
    // Run from elsewhere, so that the relative name cannot resolve against the working folder.
    ok(xtask().current_dir(std::env::temp_dir()).env("CERAMDEM_ROOT", &root).args(args).arg(&out));
    assert!(out.join("result.json").is_file());
    let without = xtask()
        .current_dir(std::env::temp_dir())
        .env_remove("CERAMDEM_ROOT")
        .args(args)
        .arg(&out)
        .output()
        .unwrap();
    assert!(!without.status.success(), "the checkout has no studies/materials/my-set.json");
    assert!(String::from_utf8_lossy(&without.stderr).contains("my-set.json"));
    std::fs::remove_dir_all(&root).ok();
}

//! Assembly files: a sealed file round-trips exactly; a truncated, corrupted (one digit
//! changed), non-text, foreign or inconsistent file is refused with an error naming the file
//! and the problem; plain-JSON files of earlier versions still load.

use dem_pack::{pack, Assembly, PackError, PackSpec};
use std::path::{Path, PathBuf};

fn scratch() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("assembly-file-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn load_error(path: &Path) -> String {
    match Assembly::load(path) {
        Ok(_) => panic!("{} was accepted", path.display()),
        Err(e @ PackError::File { .. }) => e.to_string(),
        Err(e) => panic!("wrong error kind: {e}"),
    }
}

#[test]
fn damaged_assembly_files_are_refused_naming_file_and_problem() {
    let a =
        pack(&PackSpec { width: 0.5e-3, height: 0.5e-3, resolution: 4.0, ..PackSpec::default() }).unwrap();
    let dir = scratch();
    let path = dir.join("specimen.json");
    a.save(&path).unwrap();
    assert!(Assembly::load(&path).unwrap() == a, "exact round trip");
    let good = std::fs::read(&path).unwrap();
    let name = path.display().to_string();
    let check = |bytes: &[u8], what: &str| {
        std::fs::write(&path, bytes).unwrap();
        let e = load_error(&path);
        assert!(e.contains(&name) && e.contains(what), "expected '{what}' in: {e}");
    };
    check(&good[..good.len() / 2], "truncated");
    let mut flipped = good.clone();
    let k = (good.len() / 2..good.len()).find(|&k| good[k].is_ascii_digit() && good[k] != b'3').unwrap();
    flipped[k] = b'3';
    check(&flipped, "checksum");
    check(b"\xff\xfe\x00", "not UTF-8");
    check(
        b"{\"format\":\"ceramdem-lab-checkpoint\",\"version\":1,\"payload_bytes\":2,\"fnv1a64\":\"0\"}\n{}",
        "expected 'ceramdem-assembly'",
    );
    check(b"", "unreadable assembly");

    // A plain-JSON file (earlier versions) loads; an inconsistent one is refused.
    let plain = serde_json::to_string(&a).unwrap();
    std::fs::write(&path, &plain).unwrap();
    assert!(Assembly::load(&path).unwrap() == a);
    let mut v: serde_json::Value = serde_json::from_str(&plain).unwrap();
    v["world"]["bonds"][0]["j"] = serde_json::json!(1_000_000);
    check(v.to_string().as_bytes(), "inconsistent world");
    let missing = dir.join("nope.json");
    assert!(load_error(&missing).contains("nope.json"));
    std::fs::remove_dir_all(&dir).ok();
}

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

/// Parses the sections of a LAMMPS data file: header counts and the lines of each section.
fn sections(text: &str) -> (Vec<String>, std::collections::BTreeMap<String, Vec<Vec<f64>>>) {
    let mut header = Vec::new();
    let mut body = std::collections::BTreeMap::new();
    let mut current: Option<String> = None;
    for line in text.lines().skip(1) {
        let line = line.split('#').next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        if line.chars().next().unwrap().is_ascii_alphabetic() {
            current = Some(line.to_string());
            body.insert(line.to_string(), Vec::new());
        } else if let Some(c) = &current {
            body.get_mut(c).unwrap().push(line.split_whitespace().map(|x| x.parse().unwrap()).collect());
        } else {
            header.push(line.to_string());
        }
    }
    (header, body)
}

#[test]
fn lammps_export_has_every_disk_and_intact_bond_with_the_disk_masses() {
    let mut a =
        pack(&PackSpec { width: 0.5e-3, height: 0.5e-3, resolution: 4.0, ..PackSpec::default() }).unwrap();
    // Break one bond: only intact bonds are exported.
    let (bi, bj) = (a.world.bonds()[0].i, a.world.bonds()[0].j);
    let mut json: serde_json::Value = serde_json::from_str(&a.world.to_json().unwrap()).unwrap();
    json["bonds"][0]["broken"] = serde_json::json!(true);
    // As the stepper does on a break: the pair no longer links the bond.
    for pair in json["pairs"].as_array_mut().unwrap() {
        if pair["bond"] == 0 {
            pair["bond"] = u32::MAX.into();
        }
    }
    a.world = dem_core::World::from_json(&json.to_string()).unwrap();
    let text = dem_pack::lammps_data(&a);
    let (header, body) = sections(&text);
    let n = a.world.particles().len();
    let intact = a.world.intact_bonds();
    assert!(
        header.contains(&format!("{n} atoms")) && header.contains(&format!("{intact} bonds")),
        "{header:?}"
    );
    let atoms = &body["Atoms"];
    assert_eq!(atoms.len(), n);
    let (rho, t) = (a.world.material().density, a.world.config().thickness);
    for (k, row) in atoms.iter().enumerate() {
        assert_eq!(row.len(), 8, "id molecule type diameter density x y z");
        assert_eq!(row[0] as usize, k + 1);
        let r = a.world.particles().radius()[k];
        assert_eq!(row[3], 2.0 * r);
        let lammps_mass = row[4] * 4.0 / 3.0 * std::f64::consts::PI * (row[3] / 2.0).powi(3);
        let disk_mass = rho * std::f64::consts::PI * r * r * t;
        assert!((lammps_mass / disk_mass - 1.0).abs() < 1e-12, "atom {k}: {lammps_mass} vs {disk_mass}");
        assert_eq!(
            (row[5], row[6], row[7]),
            (a.world.particles().pos()[k].x, a.world.particles().pos()[k].y, 0.0)
        );
    }
    assert_eq!(body["Velocities"].len(), n);
    let bonds: Vec<(u32, u32)> = body["Bonds"].iter().map(|b| (b[2] as u32 - 1, b[3] as u32 - 1)).collect();
    let want: Vec<(u32, u32)> = a.world.bonds().iter().filter(|b| !b.broken).map(|b| (b.i, b.j)).collect();
    assert_eq!(bonds, want);
    assert!(!bonds.contains(&(bi, bj)), "the broken bond is not exported");
    // Every atom lies inside the box.
    let lim = |s: &str| -> (f64, f64) {
        let l = header.iter().find(|l| l.ends_with(s)).unwrap();
        let v: Vec<f64> = l.split_whitespace().take(2).map(|x| x.parse().unwrap()).collect();
        (v[0], v[1])
    };
    let ((xl, xh), (yl, yh)) = (lim("xlo xhi"), lim("ylo yhi"));
    assert!(atoms.iter().all(|r| r[5] - r[3] / 2.0 >= xl && r[5] + r[3] / 2.0 <= xh));
    assert!(atoms.iter().all(|r| r[6] - r[3] / 2.0 >= yl && r[6] + r[3] / 2.0 <= yh));
    assert_eq!(lim("zlo zhi"), (-0.5 * t, 0.5 * t));
}

//! Writes the seed corpora of the fuzz targets into `fuzz/seeds/<target>/`: small files made
//! with the project's own API (a bonded cluster's checkpoint, sealed and plain; an assembly of
//! it) and copies of the shipped material and targets files (their notes shortened). Run
//! from `fuzz/` with `cargo +nightly run --release --example make_seeds`.

use dem_core::files::seal;
use dem_core::{DVec2, Material, Rect, Stepper, Wall, World, WorldConfig};
use dem_pack::assembly::{ASSEMBLY_FORMAT, ASSEMBLY_VERSION};
use dem_pack::{Assembly, GenesisReport, StageReport};
use dem_tests::session::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION};
use std::path::Path;

/// A 4 x 3 bonded cluster of disks between a floor and a platen, stepped so that pairs carry
/// shear histories.
fn cluster(walls: bool) -> World {
    let r = 5e-6;
    let mut material = Material::table2();
    material.bond_gap = 0.1 * r;
    let mut w = World::new(material, WorldConfig::default()).expect("Table 2 is valid");
    for row in 0..3 {
        for col in 0..4 {
            let x = (2.0 * col as f64 + (row % 2) as f64) * r;
            let y = row as f64 * r * 3f64.sqrt();
            w.add_particle(DVec2::new(x, y), r * (0.98 + 0.01 * ((row + col) % 3) as f64))
                .expect("a valid disk");
        }
    }
    w.install_bonds();
    if walls {
        let floor = Wall::segment(DVec2::new(-2.0 * r, -r), DVec2::new(9.0 * r, -r)).expect("a wall");
        let top = 2.0 * r * 3f64.sqrt() + r;
        let platen = Wall::segment(DVec2::new(9.0 * r, top), DVec2::new(-2.0 * r, top))
            .expect("a wall")
            .with_velocity(DVec2::new(0.0, -0.05));
        w.add_wall(floor).expect("a valid wall");
        w.add_wall(platen).expect("a valid wall");
    }
    w.set_velocity(0, DVec2::new(0.01, -0.02)).expect("particle 0 exists");
    Stepper::new().run(&mut w, 20).expect("the cluster steps");
    w
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::create_dir_all(dir).expect("seed folder");
    std::fs::write(dir.join(name), text).expect("seed file");
}

fn copy_json(from: &Path, to: &Path) {
    let mut names: Vec<_> =
        std::fs::read_dir(from).expect("shipped folder").flatten().map(|e| e.path()).collect();
    names.sort();
    for path in names.iter().filter(|p| p.extension().is_some_and(|e| e == "json")) {
        let text = std::fs::read_to_string(path).expect("shipped file");
        // The notes are prose about how the file was made; the seed keeps a short one.
        let mut v: serde_json::Value = serde_json::from_str(&text).expect("shipped JSON");
        if let Some(note) = v.get_mut("note") {
            *note = "a copy of a shipped file".into();
        }
        let text = serde_json::to_string_pretty(&v).expect("serialises");
        write(to, &path.file_name().expect("a file").to_string_lossy(), &text);
    }
}

fn main() {
    let seeds = Path::new(env!("CARGO_MANIFEST_DIR")).join("seeds");
    let studies = Path::new(env!("CARGO_MANIFEST_DIR")).join("../studies");

    let world = cluster(true).to_json().expect("serialises");
    let fresh = {
        let mut w = World::new(Material::table2(), WorldConfig::default()).expect("valid");
        w.add_particle(DVec2::ZERO, 1e-5).expect("valid");
        w.add_particle(DVec2::new(2.1e-5, 0.0), 1e-5).expect("valid");
        w.to_json().expect("serialises")
    };
    let dir = seeds.join("world_from_json");
    write(&dir, "cluster-walls.json", &world);
    write(&dir, "two-disks-fresh.json", &fresh);

    let bare = cluster(false);
    let report = GenesisReport {
        particles: bare.particles().len(),
        bonds: bare.bonds().len(),
        porosity: 0.12,
        coordination_contacts: 3.5,
        bonds_per_particle: 3.0,
        floater_fraction: 0.0,
        fabric_anisotropy: 0.05,
        installed_stress_pa: 1e6,
        residual_mean_stress_pa: -2e5,
        radius_range: (4.9e-6, 5.0e-6),
        seconds: 0.01,
        seed: 1,
        resolution: 4.0,
        stages: vec![StageReport {
            name: "settle".into(),
            steps: 20,
            seconds: 0.01,
            stop: "goal".into(),
            unbalanced_ratio: 1e-3,
        }],
    };
    let asm = Assembly {
        world: bare,
        specimen: Rect::new(DVec2::new(-5e-6, -5e-6), DVec2::new(4e-5, 2.5e-5)),
        report,
    };
    let plain = serde_json::to_string(&asm).expect("serialises");
    let dir = seeds.join("assembly_load");
    write(&dir, "cluster-sealed.assembly", &seal(ASSEMBLY_FORMAT, ASSEMBLY_VERSION, &plain));
    write(&dir, "cluster-plain.json", &plain);

    let dir = seeds.join("world_load");
    write(&dir, "cluster-sealed.ckpt", &seal(CHECKPOINT_FORMAT, CHECKPOINT_VERSION, &world));
    write(&dir, "fresh-sealed.assembly", &seal(ASSEMBLY_FORMAT, ASSEMBLY_VERSION, &fresh));
    write(&dir, "tiny-sealed.run", &seal("ceramdem-run", 1, "{\"a\":1.5}"));

    let dir = seeds.join("material_json");
    copy_json(&studies.join("materials"), &dir);
    write(&dir, "table2.json", &serde_json::to_string_pretty(&Material::table2()).expect("serialises"));

    copy_json(&studies.join("targets"), &seeds.join("calibration_targets"));

    // Edits for `world_fields` (11 bytes each: kind, index, eight bytes of value): the first
    // number set to an extreme, and the last array grown by one item.
    let dir = seeds.join("world_fields");
    std::fs::create_dir_all(&dir).expect("seed folder");
    std::fs::write(dir.join("extreme-first"), [2u8, 0, 0, 7, 0, 0, 0, 0, 0, 0, 0]).expect("seed file");
    std::fs::write(dir.join("grow-last"), [1u8, 255, 255, 0, 0, 0, 0, 0, 0, 0, 0]).expect("seed file");
}

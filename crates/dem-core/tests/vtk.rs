//! VTK output read back by an independent reader (VTK's own `vtkXMLPolyDataReader` through
//! the `vtk` Python package): point and cell counts and array values of every part, in both
//! encodings; the `.pvd` collection; and the per-particle stress against the average stress.

mod common;

use common::lattice_world;
use dem_core::measure::average_stress;
use dem_core::particle_stress::particle_stresses;
use dem_core::vtk::{part_path, write_snapshot, Encoding, Part, VtkSeries};
use dem_core::{DVec2, Rect, Stepper, Wall, World, WorldConfig};
use std::path::{Path, PathBuf};
use std::process::Command;

const READER: &str = r#"
import json, sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
out = {}
for f in sys.argv[1:]:
    r = vtkXMLPolyDataReader()
    r.SetFileName(f)
    r.Update()
    if r.GetErrorCode() != 0:
        raise SystemExit("vtk could not read " + f)
    d = r.GetOutput()
    def arrays(data):
        res = {}
        for k in range(data.GetNumberOfArrays()):
            a = data.GetArray(k)
            res[a.GetName()] = [float(x) for x in vtk_to_numpy(a).ravel()]
        return res
    pts = d.GetPoints()
    out[f] = {
        "points": d.GetNumberOfPoints(),
        "verts": d.GetNumberOfVerts(),
        "lines": d.GetNumberOfLines(),
        "xy": [] if pts is None else [float(x) for x in vtk_to_numpy(pts.GetData())[:, :2].ravel()],
        "point_data": arrays(d.GetPointData()),
        "cell_data": arrays(d.GetCellData()),
    }
print(json.dumps(out))
"#;

/// Runs the reader on `files`; `None` (with a notice) if python or vtk is missing outside CI.
fn read_back(files: &[PathBuf]) -> Option<serde_json::Value> {
    let ci = std::env::var("CI").map(|v| v == "true").unwrap_or(false);
    let out = Command::new("python3").arg("-c").arg(READER).args(files).output();
    let missing = |why: String| {
        if ci {
            panic!("CI=true but the independent VTK reader cannot run: {why} (.ci/run installs `vtk`)");
        }
        eprintln!("NOTICE: skipping the independent VTK read-back: {why}");
        None
    };
    match out {
        Err(e) => missing(format!("python3 not found ({e})")),
        Ok(o) if !o.status.success() => {
            let err = String::from_utf8_lossy(&o.stderr).to_string();
            if err.contains("ModuleNotFoundError") {
                missing(format!("python3 has no `vtk` package: {err}"))
            } else {
                panic!("the VTK reader failed on {files:?}: {err}")
            }
        }
        Ok(o) => Some(serde_json::from_slice(&o.stdout).expect("reader prints JSON")),
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("vtk-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A bonded block on a wall, its top row pulled up fast enough to break bonds.
fn cracked_world() -> (World, Vec<DVec2>) {
    let s = 1e-5;
    let cfg = WorldConfig { damping: dem_core::DampingParams::NONE, ..WorldConfig::default() };
    let mut w = lattice_world(8, 6, s, 3, cfg);
    let reference = w.particles().pos().to_vec();
    w.add_wall(Wall::segment(DVec2::new(-s, -0.5 * s), DVec2::new(9.0 * s, -0.5 * s)).unwrap()).unwrap();
    let top = reference.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    for k in 0..reference.len() {
        if reference[k].y > top - 0.1 * s {
            w.set_velocity(k, DVec2::new(0.0, 100.0)).unwrap();
        }
    }
    let mut stepper = Stepper::new();
    for _ in 0..2000 {
        stepper.step(&mut w).unwrap();
        if w.cracks().len() >= 3 {
            break;
        }
    }
    assert!(!w.cracks().is_empty(), "the fixture must crack");
    (w, reference)
}

fn values(v: &serde_json::Value, file: &Path, group: &str, name: &str) -> Vec<f64> {
    v[file.to_str().unwrap()][group][name]
        .as_array()
        .unwrap_or_else(|| panic!("{} has no {group} array '{name}'", file.display()))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn snapshots_read_back_with_vtk_in_both_encodings() {
    let (world, reference) = cracked_world();
    let n = world.particles().len();
    let intact: Vec<_> = world.bonds().iter().filter(|b| !b.broken).copied().collect();
    for enc in [Encoding::Ascii, Encoding::Base64] {
        let dir = scratch(&format!("{enc:?}"));
        let files = write_snapshot(&world, Some(&reference), &dir, "snap", enc).unwrap();
        assert_eq!(files[0], part_path(&dir, "snap", Part::Particles));
        let Some(v) = read_back(&files) else { return };
        let f = |k: usize| &v[files[k].to_str().unwrap()];
        // Counts of every part.
        assert_eq!(f(0)["points"], n);
        assert_eq!(f(0)["verts"], n);
        assert_eq!(f(1)["points"], n);
        assert_eq!(f(1)["lines"], intact.len());
        assert_eq!(f(2)["lines"], world.cracks().len());
        assert_eq!(f(2)["points"], 2 * world.cracks().len());
        assert_eq!(f(3)["lines"], 1);
        // Values, exactly (both encodings carry every f64 bit).
        let xy: Vec<f64> = world.particles().pos().iter().flat_map(|p| [p.x, p.y]).collect();
        let read_xy: Vec<f64> = f(0)["xy"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        assert_eq!(read_xy, xy, "{enc:?} positions");
        assert_eq!(values(&v, &files[0], "point_data", "radius"), world.particles().radius());
        let disp = values(&v, &files[0], "point_data", "displacement");
        for k in 0..n {
            let d = world.particles().pos()[k] - reference[k];
            assert_eq!(&disp[3 * k..3 * k + 3], &[d.x, d.y, 0.0], "{enc:?} displacement {k}");
        }
        let normal: Vec<f64> = intact.iter().map(|b| b.normal).collect();
        assert_eq!(values(&v, &files[1], "cell_data", "normal_force"), normal, "{enc:?} bond forces");
        let steps: Vec<f64> = world.cracks().iter().map(|c| c.step as f64).collect();
        assert_eq!(values(&v, &files[2], "cell_data", "step"), steps);
        let counts = values(&v, &files[0], "point_data", "bond_count");
        assert_eq!(counts.iter().sum::<f64>(), 2.0 * intact.len() as f64);
        let sxx: Vec<f64> = particle_stresses(&world).iter().map(|s| s.xx).collect();
        assert_eq!(values(&v, &files[0], "point_data", "stress_xx"), sxx);
    }
}

#[test]
fn a_series_lists_every_part_of_every_snapshot_and_replaces_a_restated_stem() {
    let (mut world, reference) = cracked_world();
    let dir = scratch("series");
    let mut series = VtkSeries::new(&dir, "run", Encoding::Base64);
    series.write(&world, Some(&reference), "step0").unwrap();
    Stepper::new().run(&mut world, 10).unwrap();
    series.write(&world, Some(&reference), "peak").unwrap();
    Stepper::new().run(&mut world, 10).unwrap();
    series.write(&world, Some(&reference), "peak").unwrap();
    assert_eq!(series.entries.len(), 2);
    let pvd = std::fs::read_to_string(series.pvd_path()).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), 8, "{pvd}");
    for part in Part::ALL {
        assert!(pvd.contains(&format!("file=\"peak_{}.vtp\"", part.name())));
        assert!(part_path(&dir, "peak", part).is_file());
    }
    let t = world.clock().time;
    assert!(pvd.contains(&format!("timestep=\"{t:?}\"")), "the replaced entry has the new time");
}

#[test]
fn particle_stresses_sum_to_the_average_stress() {
    let (mut world, _) = cracked_world();
    Stepper::new().run(&mut world, 5).unwrap();
    let p = world.particles();
    let t = world.config().thickness;
    let region = Rect::new(DVec2::splat(-1.0), DVec2::splat(1.0));
    let avg = average_stress(&world, &region);
    let s = particle_stresses(&world);
    let weighted = |f: &dyn Fn(&dem_core::measure::Tensor2) -> f64| {
        (0..p.len()).map(|k| std::f64::consts::PI * p.radius()[k].powi(2) * t * f(&s[k])).sum::<f64>()
            / (region.area() * t)
    };
    for (name, got, want) in [
        ("xx", weighted(&|s| s.xx), avg.xx),
        ("yy", weighted(&|s| s.yy), avg.yy),
        ("xy", weighted(&|s| s.xy), avg.xy),
    ] {
        assert!(want != 0.0, "{name} must be loaded");
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{name}: {got:e} vs {want:e}");
    }
}

#[test]
fn a_wrong_reference_length_is_an_error_not_a_panic() {
    let (world, reference) = cracked_world();
    let dir = scratch("badref");
    let e = write_snapshot(&world, Some(&reference[1..]), &dir, "x", Encoding::Ascii).unwrap_err();
    assert!(e.to_string().contains("reference position"), "{e}");
}

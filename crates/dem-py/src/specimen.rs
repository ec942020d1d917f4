//! Specimens and pores: `pack()` makes a bonded specimen (PFC-style genesis, then the
//! material set's micro-parameters), pores are placed at random by count and size or by
//! target content under explicit policies, and carved into the specimen: the steps of
//! dem-study's specimen recipe (`SpecimenRecipe`, `PoreRecipe`, `carve_pores`), one by one.

use crate::arrays::to_python;
use crate::errors::{invalid, must_exist, OrRaise};
use crate::material::PyMaterial;
use crate::world::PyWorld;
use dem_core::{DVec2, Rect};
use dem_defects::{equal_content_semi_minor, BoundaryPolicy, CarveReport, Ellipse, OverlapPolicy, PoreSpec};
use dem_pack::{Assembly, PackSpec};
use dem_study::recipe::{carve_pores, PoreRecipe, SpecimenRecipe};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;

/// A packed, bonded specimen: its world, the specimen rectangle, the genesis report and the
/// pores carved so far. Lengths in m, stresses in Pa.
#[pyclass(module = "ceramdem", name = "Specimen")]
#[derive(Clone)]
pub struct PySpecimen {
    /// The assembly (world, rectangle, genesis report).
    pub asm: Assembly,
    /// Pores carved, in order.
    pub pores: Vec<Ellipse>,
}

impl PySpecimen {
    /// True if pores were carved.
    pub fn has_pores(&self) -> bool {
        !self.pores.is_empty()
    }
}

#[pymethods]
impl PySpecimen {
    /// Loads a specimen saved by `save()` (or `cargo xtask pack --out`). Raises
    /// `FileNotFoundError`, or `OSError` for a damaged file. Pore outlines are not stored in
    /// the file: a loaded specimen has `pores == []` (its carved particles stay removed).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        must_exist(&path)?;
        Ok(PySpecimen { asm: Assembly::load(&path).or_raise()?, pores: Vec::new() })
    }

    /// Writes the specimen atomically as a sealed assembly file (JSON; every float exact).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.asm.save(&path).or_raise()
    }

    /// A copy of the specimen's world.
    #[getter]
    fn world(&self) -> PyWorld {
        PyWorld::wrap(self.asm.world.clone())
    }

    /// Number of particles.
    #[getter]
    fn particles(&self) -> usize {
        self.asm.world.particles().len()
    }

    /// Number of intact bonds.
    #[getter]
    fn bonds(&self) -> usize {
        self.asm.world.intact_bonds()
    }

    /// Specimen width (m).
    #[getter]
    fn width(&self) -> f64 {
        self.asm.specimen.width()
    }

    /// Specimen height (m).
    #[getter]
    fn height(&self) -> f64 {
        self.asm.specimen.height()
    }

    /// Specimen area (m^2), the `A` of the pore content.
    #[getter]
    fn area(&self) -> f64 {
        self.asm.specimen.area()
    }

    /// The specimen rectangle `(xmin, ymin, xmax, ymax)` (m).
    #[getter]
    fn bounds(&self) -> (f64, f64, f64, f64) {
        let r = self.asm.specimen;
        (r.min.x, r.min.y, r.max.x, r.max.y)
    }

    /// Resolution factor F the specimen was packed at.
    #[getter]
    fn resolution(&self) -> f64 {
        self.asm.report.resolution
    }

    /// Seed of the genesis.
    #[getter]
    fn seed(&self) -> u64 {
        self.asm.report.seed
    }

    /// Mean particle radius (m).
    #[getter]
    fn mean_radius(&self) -> f64 {
        self.asm.world.particles().mean_radius()
    }

    /// The genesis report as a dict (particles, bonds, porosity, coordination, stages, ...).
    #[getter]
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.asm.report)
    }

    /// The pores carved so far.
    #[getter]
    fn pores(&self) -> Vec<PyPore> {
        self.pores.iter().copied().map(PyPore).collect()
    }

    /// The specimen's material (micro-parameters; the bond gap as held by the world, i.e.
    /// scaled by the resolution).
    #[getter]
    fn material(&self) -> PyMaterial {
        PyMaterial::plain(*self.asm.world.material())
    }

    /// Deletes the particles whose centres lie in one of `pores` (and their bonds); returns
    /// the carve report (content `p`, eccentricity `q`, ...) over the specimen area.
    fn carve(&mut self, pores: Vec<PyRef<'_, PyPore>>) -> PyResult<PyCarveReport> {
        let pores: Vec<Ellipse> = pores.iter().map(|p| p.0).collect();
        let report = carve_pores(&mut self.asm, &pores).or_raise()?;
        self.pores.extend(pores);
        Ok(PyCarveReport(report))
    }

    /// A copy of the specimen.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Specimen({:.3} x {:.3} mm, resolution {}, seed {}, {} particles, {} bonds, {} pores)",
            self.asm.specimen.width() * 1e3,
            self.asm.specimen.height() * 1e3,
            self.asm.report.resolution,
            self.asm.report.seed,
            self.asm.world.particles().len(),
            self.asm.world.intact_bonds(),
            self.pores.len()
        )
    }
}

/// Packs a bonded specimen `width` x `height` (m) at resolution `resolution` (every radius
/// times F; 1 = the paper's 4.5-6.75 um disks) from `seed`, with PFC's bonded-material
/// genesis. With a material set that has a `genesis` material, the specimen is packed and
/// bonded with that and then given `material` (as `cargo xtask lab --material` does).
/// `material=None` is Table 2. The GIL is released while packing. Raises `ValueError` for a
/// request out of range (naming the field).
#[pyfunction]
#[pyo3(signature = (width=2e-3, height=4e-3, resolution=1.0, seed=1, material=None, *, porosity=0.16, isotropic_stress=20e6, r_min=4.5e-6, radius_ratio=1.5))]
#[allow(clippy::too_many_arguments)]
pub fn pack(
    py: Python<'_>,
    width: f64,
    height: f64,
    resolution: f64,
    seed: u64,
    material: Option<PyRef<'_, PyMaterial>>,
    porosity: f64,
    isotropic_stress: f64,
    r_min: f64,
    radius_ratio: f64,
) -> PyResult<PySpecimen> {
    let m = material.map(|m| m.clone()).unwrap_or_else(|| PyMaterial::plain(dem_core::Material::table2()));
    let spec = PackSpec {
        width,
        height,
        resolution,
        seed,
        porosity,
        isotropic_stress,
        r_min,
        radius_ratio,
        ..PackSpec::default()
    };
    // The specimen recipe of the studies and the lab (packed with the genesis material, if
    // any, then given the set's).
    let recipe = SpecimenRecipe::intact(m.specimen_material(), spec);
    let asm = py.detach(|| recipe.pack().map(|(asm, _)| asm));
    Ok(PySpecimen { asm: asm.or_raise()?, pores: Vec::new() })
}

/// An elliptical pore: centre `(x, y)` (m), semi-major axis `a` and semi-minor axis `b` (m),
/// inclination `theta` of the major axis from +x (rad).
#[pyclass(module = "ceramdem", name = "Pore", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyPore(pub Ellipse);

#[pymethods]
impl PyPore {
    /// A pore; raises `ValueError` for `a < b`, a non-positive axis or a non-finite value.
    #[new]
    fn new(x: f64, y: f64, a: f64, b: f64, theta: f64) -> PyResult<Self> {
        Ok(PyPore(Ellipse::new(DVec2::new(x, y), a, b, theta).or_raise()?))
    }
    /// Centre `(x, y)` (m).
    #[getter]
    fn centre(&self) -> (f64, f64) {
        let c = self.0.centre();
        (c.x, c.y)
    }
    /// Semi-major axis (m).
    #[getter]
    fn a(&self) -> f64 {
        self.0.a()
    }
    /// Semi-minor axis (m).
    #[getter]
    fn b(&self) -> f64 {
        self.0.b()
    }
    /// Inclination of the major axis from +x (rad).
    #[getter]
    fn theta(&self) -> f64 {
        self.0.theta()
    }
    /// Aspect ratio `b / a`.
    #[getter]
    fn aspect_ratio(&self) -> f64 {
        self.0.aspect_ratio()
    }
    /// Area `pi a b` (m^2).
    #[getter]
    fn area(&self) -> f64 {
        self.0.area()
    }
    /// True if the point `(x, y)` lies inside the pore.
    fn contains(&self, x: f64, y: f64) -> bool {
        self.0.contains(DVec2::new(x, y))
    }
    fn __repr__(&self) -> String {
        let c = self.0.centre();
        format!(
            "Pore(x={:e}, y={:e}, a={:e}, b={:e}, theta={})",
            c.x,
            c.y,
            self.0.a(),
            self.0.b(),
            self.0.theta()
        )
    }
}

/// What carving did: `content` p (eq 9) and `eccentricity` q (eq 13) of the pores over the
/// specimen area, `density` 3p + q, the union area of overlapping pores, the particles and
/// bonds removed and the solid area actually removed.
#[pyclass(module = "ceramdem", name = "CarveReport", frozen)]
#[derive(Clone)]
pub struct PyCarveReport(pub CarveReport);

#[pymethods]
impl PyCarveReport {
    /// Pores carved.
    #[getter]
    fn pore_count(&self) -> usize {
        self.0.pore_count
    }
    /// Specimen area A (m^2).
    #[getter]
    fn specimen_area(&self) -> f64 {
        self.0.specimen_area
    }
    /// Nominal pore content p = sum(pi a b) / A (-).
    #[getter]
    fn content(&self) -> f64 {
        self.0.content
    }
    /// Eccentricity q = sum(pi (a - b)^2) / A (-).
    #[getter]
    fn eccentricity(&self) -> f64 {
        self.0.eccentricity
    }
    /// Pore density 3p + q (-).
    #[getter]
    fn density(&self) -> f64 {
        self.0.density
    }
    /// Pairs of overlapping pores.
    #[getter]
    fn overlapping_pairs(&self) -> usize {
        self.0.overlapping_pairs
    }
    /// Area covered by the pores (overlaps once) (m^2).
    #[getter]
    fn pore_union_area(&self) -> f64 {
        self.0.pore_union_area
    }
    /// Union area over A (-).
    #[getter]
    fn union_content(&self) -> f64 {
        self.0.union_content
    }
    /// Particles deleted.
    #[getter]
    fn removed_particles(&self) -> usize {
        self.0.removed_particles
    }
    /// Particles left.
    #[getter]
    fn remaining_particles(&self) -> usize {
        self.0.remaining_particles
    }
    /// Bonds deleted with them.
    #[getter]
    fn removed_bonds(&self) -> usize {
        self.0.removed_bonds
    }
    /// Solid (disk) area deleted (m^2).
    #[getter]
    fn removed_solid_area(&self) -> f64 {
        self.0.removed_solid_area
    }
    /// Solid area deleted over the solid area before (-).
    #[getter]
    fn removed_solid_fraction(&self) -> f64 {
        self.0.removed_solid_fraction
    }
    /// The report as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.0)
    }
    fn __repr__(&self) -> String {
        format!(
            "CarveReport(pores={}, p={:.5}, q={:.5}, removed_particles={})",
            self.0.pore_count, self.0.content, self.0.eccentricity, self.0.removed_particles
        )
    }
}

/// Places `count` equal pores of aspect ratio `aspect_ratio` (b/a in (0, 1]) at random in the
/// specimen (or in `region = (xmin, ymin, xmax, ymax)`), reproducibly from `seed`. Give the
/// size by exactly one of: `b2`, the semi-minor axis (m) of the paper's Table 4 at Ar = 0.5
/// (the pore keeps that area: b = b2 sqrt(Ar / 0.5)); `semi_minor`, b itself (m); or
/// `content`, the target pore content p of the specimen area.
///
/// Policies: `overlap="allow"` (pores may overlap) or `"reject"` (a candidate closer than
/// `min_gap` m to a placed pore is redrawn); `boundary="centre_inside"` (pores may cut the
/// edge; the paper's literal reading) or `"fully_inside"`; `max_tries` candidates per pore.
/// Returns the pores (carve them with `Specimen.carve`). Raises `ValueError` for bad input and
/// `SimulationError` if a pore finds no admissible place.
#[pyfunction]
#[pyo3(signature = (specimen, count, aspect_ratio, *, b2=None, semi_minor=None, content=None, seed=1, overlap="allow", min_gap=0.0, boundary="centre_inside", max_tries=10000, region=None))]
#[allow(clippy::too_many_arguments)]
pub fn place_pores(
    specimen: PyRef<'_, PySpecimen>,
    count: usize,
    aspect_ratio: f64,
    b2: Option<f64>,
    semi_minor: Option<f64>,
    content: Option<f64>,
    seed: u64,
    overlap: &str,
    min_gap: f64,
    boundary: &str,
    max_tries: u32,
    region: Option<(f64, f64, f64, f64)>,
) -> PyResult<Vec<PyPore>> {
    let rect = match region {
        Some((x0, y0, x1, y1)) => Rect::try_new(DVec2::new(x0, y0), DVec2::new(x1, y1)).or_raise()?,
        None => specimen.asm.specimen,
    };
    let spec = match (b2, semi_minor, content) {
        (Some(b2), None, None) => {
            // Checked as a pore set first, so that a bad value is named as one.
            PoreSpec::new(count, aspect_ratio, b2).or_raise()?;
            PoreSpec::new(count, aspect_ratio, equal_content_semi_minor(b2, 0.5, aspect_ratio).or_raise()?)
        }
        (None, Some(b), None) => PoreSpec::new(count, aspect_ratio, b),
        (None, None, Some(p)) => PoreSpec::from_content(count, aspect_ratio, p, specimen.asm.specimen.area()),
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of b2 (m, Table 4's semi-minor axis at Ar = 0.5), semi_minor (m) or content (p)",
            ))
        }
    }
    .or_raise()?;
    let overlap = match overlap {
        "allow" => OverlapPolicy::Allow,
        "reject" => OverlapPolicy::Reject { min_gap },
        other => return Err(invalid("overlap", format!("'{other}'"), "'allow' or 'reject'")),
    };
    let boundary = match boundary {
        "centre_inside" | "center_inside" => BoundaryPolicy::CentreInside,
        "fully_inside" => BoundaryPolicy::FullyInside,
        other => return Err(invalid("boundary", format!("'{other}'"), "'centre_inside' or 'fully_inside'")),
    };
    let pores = PoreRecipe { spec, overlap, boundary, seed }.place_in(rect, max_tries).or_raise()?;
    Ok(pores.into_iter().map(PyPore).collect())
}

/// Semi-minor axis (m) at aspect ratio `ar_target` of a pore with the area of one of
/// semi-minor axis `b_ref` at `ar_ref` (eq 10 generalised): `b_ref sqrt(ar_target / ar_ref)`.
#[pyfunction]
#[pyo3(signature = (b_ref, ar_ref, ar_target))]
pub fn equal_content_b(b_ref: f64, ar_ref: f64, ar_target: f64) -> PyResult<f64> {
    equal_content_semi_minor(b_ref, ar_ref, ar_target).or_raise()
}

/// The paper's Table 4: a list of `(N, b2_um, p2)` for N = 10..50 pores of Ar = 0.5 with
/// semi-minor axis b2 = 20..50 um in the 8 mm^2 specimen.
#[pyfunction]
pub fn table4() -> Vec<(usize, u32, f64)> {
    dem_defects::table4().into_iter().map(|r| (r.count, r.semi_minor_um, r.p2)).collect()
}

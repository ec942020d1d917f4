//! Specimens and pores: `pack()` makes a bonded specimen (PFC-style genesis, then the
//! material set's micro-parameters), pores are placed at random by count and size or by
//! target content under explicit policies, and carved into the specimen: the steps of
//! dem-study's specimen recipe (`SpecimenRecipe`, `PoreRecipe`, `carve_pores`), one by one.

use crate::arrays::{read_disks, to_python};
use crate::errors::{invalid, must_exist, OrRaise};
use crate::material::PyMaterial;
use crate::world::PyWorld;
use dem_core::{DVec2, Rect};
use dem_defects::{equal_content_semi_minor, BoundaryPolicy, CarveReport, Ellipse, OverlapPolicy, PoreSpec};
use dem_pack::{Assembly, PackSpec};
use dem_study::recipe::{carve_pores, PoreRecipe, SpecimenRecipe};
use numpy::{AllowTypeChange, PyArrayLike1, PyArrayLike2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Mutex;

/// A packed, bonded specimen: its world, the specimen rectangle, the genesis report and the
/// pores carved so far. Lengths in m, stresses in Pa.
#[pyclass(module = "ceramdem", name = "Specimen")]
pub struct PySpecimen {
    /// The assembly (world, rectangle, genesis report).
    pub asm: Assembly,
    /// Pores carved, in order.
    pub pores: Vec<Ellipse>,
    /// The world handed out by `Specimen.world` (one copy until the specimen changes).
    view: Mutex<Option<Py<PyWorld>>>,
}

impl Clone for PySpecimen {
    fn clone(&self) -> Self {
        PySpecimen::new(self.asm.clone(), self.pores.clone())
    }
}

impl PySpecimen {
    /// A specimen of `asm` with the pores carved into it.
    pub fn new(asm: Assembly, pores: Vec<Ellipse>) -> PySpecimen {
        PySpecimen { asm, pores, view: Mutex::new(None) }
    }

    /// True if pores were carved.
    pub fn has_pores(&self) -> bool {
        !self.pores.is_empty()
    }

    /// Forgets the world view (after the specimen changed).
    fn invalidate_view(&self) {
        *self.view.lock().unwrap_or_else(|e| e.into_inner()) = None;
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
        Ok(PySpecimen::new(Assembly::load(&path).or_raise()?, Vec::new()))
    }

    /// A specimen from one's own disks: `positions` (n, 2) and `radii` (n,) (m), bonded by
    /// the material's gap (every pair whose surfaces are at most `material.bond_gap` x
    /// `coarsening` apart, overlapping pairs included) or, with `bonds`, exactly the pairs of
    /// that (m, 2) integer array. The specimen rectangle is `bounds` (m), `(x_min, y_min,
    /// x_max, y_max)`, by default the disks' extent; `coarsening` (-) is the factor the radii
    /// were multiplied by (1 for the paper's 4.5-6.75 um disks; it scales the material's bond
    /// gap as `pack()` does). `material=None` is Table 2. The specimen is not relaxed: give
    /// positions in equilibrium (or step a `World` first and use `Specimen.from_world`).
    /// Raises `ValueError` naming a field out of range.
    #[staticmethod]
    #[pyo3(signature = (positions, radii, *, material=None, coarsening=1.0, bounds=None, bonds=None))]
    fn from_arrays(
        positions: PyArrayLike2<'_, f64, AllowTypeChange>,
        radii: PyArrayLike1<'_, f64, AllowTypeChange>,
        material: Option<PyRef<'_, PyMaterial>>,
        coarsening: f64,
        bounds: Option<(f64, f64, f64, f64)>,
        bonds: Option<PyArrayLike2<'_, i64, AllowTypeChange>>,
    ) -> PyResult<Self> {
        let (pos, r) = read_disks(&positions, &radii)?;
        if pos.is_empty() {
            return Err(invalid("positions.shape[0]", 0, ">= 1"));
        }
        if !(coarsening.is_finite() && coarsening > 0.0) {
            return Err(invalid("coarsening", coarsening, "> 0 (the factor the radii were multiplied by)"));
        }
        let mut m = material.map(|m| m.material).unwrap_or_else(dem_core::Material::table2);
        m.bond_gap *= coarsening;
        let mut world = dem_core::World::new(m, dem_core::WorldConfig::default()).or_raise()?;
        for (p, r) in pos.iter().zip(&r) {
            world.add_particle(*p, *r).or_raise()?;
        }
        match bonds {
            None => {
                world.install_bonds();
            }
            Some(b) => {
                let b = b.as_array();
                if b.ncols() != 2 {
                    return Err(invalid(
                        "bonds.shape[1]",
                        b.ncols(),
                        "2 (an (m, 2) array of particle indices)",
                    ));
                }
                for row in b.rows() {
                    let index = |v: i64| {
                        usize::try_from(v).map_err(|_| invalid("bonds", v, ">= 0 (particle indices)"))
                    };
                    world.add_bond(index(row[0])?, index(row[1])?).or_raise()?;
                }
            }
        }
        let rect = match bounds {
            Some((x0, y0, x1, y1)) => Rect::try_new(DVec2::new(x0, y0), DVec2::new(x1, y1)).or_raise()?,
            None => extent(&pos, &r)?,
        };
        Ok(PySpecimen::new(Assembly::from_world(world, rect, coarsening).or_raise()?, Vec::new()))
    }

    /// A specimen from a `World` built and relaxed in Python (a copy of it: particles,
    /// bonds, material, state). The world must have no walls (remove them by building the
    /// world without, or copy the particles into `from_arrays`). `bounds` (m) and
    /// `coarsening` (-) as in `from_arrays` (the world's bond gap stays as it is: it is
    /// already at the world's scale). Raises `ValueError` naming what does not fit.
    #[staticmethod]
    #[pyo3(signature = (world, *, coarsening=1.0, bounds=None))]
    fn from_world(
        world: PyRef<'_, PyWorld>,
        coarsening: f64,
        bounds: Option<(f64, f64, f64, f64)>,
    ) -> PyResult<Self> {
        let w = world.world.clone();
        let rect = match bounds {
            Some((x0, y0, x1, y1)) => Rect::try_new(DVec2::new(x0, y0), DVec2::new(x1, y1)).or_raise()?,
            None => {
                let p = w.particles();
                extent(p.pos(), p.radius())?
            }
        };
        Ok(PySpecimen::new(Assembly::from_world(w, rect, coarsening).or_raise()?, Vec::new()))
    }

    /// Writes the specimen atomically as a sealed assembly file (JSON; every float exact).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.asm.save(&path).or_raise()
    }

    /// The specimen's world, to read (positions, bonds, contact forces, ...): the same
    /// object on every access until the specimen changes (`carve`), so reading it in a loop
    /// copies nothing. It is a snapshot: stepping or editing it does not change the
    /// specimen. Call `world.copy()` for a world of your own to step; editing the view itself
    /// still works (it then stops being the view, and the next access makes a new one) but is
    /// deprecated and warns.
    #[getter]
    fn world(&self, py: Python<'_>) -> PyResult<Py<PyWorld>> {
        let mut view = self.view.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(w) = view.as_ref() {
            // A view that was edited (or is being stepped) is no longer the specimen's.
            if w.bind(py).try_borrow().map(|w| w.is_view()).unwrap_or(false) {
                return Ok(w.clone_ref(py));
            }
        }
        let w = Py::new(py, PyWorld::view(self.asm.world.clone()))?;
        *view = Some(w.clone_ref(py));
        Ok(w)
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

    /// The coarsening the specimen was packed at (-, the factor its radii were multiplied
    /// by; 1 = the paper's disks, larger is coarser).
    #[getter]
    fn coarsening(&self) -> f64 {
        self.asm.report.resolution
    }

    /// The old name of `coarsening` (-; deprecated, it warns).
    #[getter]
    fn resolution(&self, py: Python<'_>) -> PyResult<f64> {
        deprecated_name(py, "Specimen.resolution", "Specimen.coarsening")?;
        Ok(self.asm.report.resolution)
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
        self.invalidate_view();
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
            "Specimen({:.3} x {:.3} mm, coarsening {}, seed {}, {} particles, {} bonds, {} pores)",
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

/// Warns that `old` is deprecated in favour of `new` (DeprecationWarning, at the caller).
pub(crate) fn deprecated_name(py: Python<'_>, old: &str, new: &str) -> PyResult<()> {
    let warning = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
    let message =
        std::ffi::CString::new(format!("{old} is deprecated since 0.5: use {new} (the same value)"))
            .expect("no NUL in names");
    PyErr::warn(py, &warning, &message, 2)
}

/// The coarsening from the new keyword or the deprecated `resolution` (warning); both given
/// is an error; neither is 1.
pub(crate) fn coarsening_of(
    py: Python<'_>,
    coarsening: Option<f64>,
    resolution: Option<f64>,
) -> PyResult<f64> {
    match (coarsening, resolution) {
        (Some(_), Some(r)) => {
            Err(invalid("resolution", r, "not given together with coarsening (it is its old name)"))
        }
        (None, Some(r)) => {
            deprecated_name(py, "the keyword resolution", "coarsening")?;
            Ok(r)
        }
        (Some(c), None) if !(c.is_finite() && c > 0.0) => Err(invalid(
            "coarsening",
            c,
            "> 0 (the factor the radii are multiplied by; 1 = the paper's disks)",
        )),
        (c, None) => Ok(c.unwrap_or(1.0)),
    }
}

/// The bounding box of disks (their extent, radii included).
fn extent(pos: &[DVec2], r: &[f64]) -> PyResult<Rect> {
    if pos.is_empty() {
        return Err(invalid("particles", 0, ">= 1"));
    }
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for (p, r) in pos.iter().zip(r) {
        lo = lo.min(*p - DVec2::splat(*r));
        hi = hi.max(*p + DVec2::splat(*r));
    }
    Rect::try_new(lo, hi).or_raise()
}

/// Packs a bonded specimen `width` (m) x `height` (m) from `seed`, with PFC's bonded-material
/// genesis, at `coarsening` (-, the factor every radius is multiplied by: 1 = the paper's
/// 4.5-6.75 um disks, 2 = disks twice as large, so about 4 times fewer of them; larger is
/// coarser). The disks are drawn between `r_min` (m) and `radius_ratio` (-) times it and
/// then multiplied by `coarsening`; the material's `bond_gap` (m, given at coarsening 1) is
/// multiplied by it too, so a coarser specimen has the same bond network per particle.
/// `porosity` (-) is the target 2D porosity and `isotropic_stress` (Pa) the stress installed
/// before bonding. With a material set that has a `genesis` material, the specimen is
/// packed and bonded with that and then given `material` (as `cargo xtask lab --material`
/// does); `material=None` is Table 2. `resolution` (-) is the old name of `coarsening`
/// (deprecated; it warns). The GIL is released while packing. Raises `ValueError` for a
/// request out of range (naming the field).
#[pyfunction]
#[pyo3(signature = (width=2e-3, height=4e-3, coarsening=None, seed=1, material=None, *, porosity=0.16, isotropic_stress=20e6, r_min=4.5e-6, radius_ratio=1.5, resolution=None))]
#[allow(clippy::too_many_arguments)]
pub fn pack(
    py: Python<'_>,
    width: f64,
    height: f64,
    coarsening: Option<f64>,
    seed: u64,
    material: Option<PyRef<'_, PyMaterial>>,
    porosity: f64,
    isotropic_stress: f64,
    r_min: f64,
    radius_ratio: f64,
    resolution: Option<f64>,
) -> PyResult<PySpecimen> {
    let resolution = coarsening_of(py, coarsening, resolution)?;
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
    Ok(PySpecimen::new(asm.or_raise()?, Vec::new()))
}

/// An elliptical pore: centre `x` (m), `y` (m), semi-major axis `a` (m), semi-minor axis
/// `b` (m), inclination `theta` (rad) of the major axis from +x.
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
    /// True if the point `x` (m), `y` (m) lies inside the pore.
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

/// Places `count` equal pores of aspect ratio `aspect_ratio` (-, b/a in (0, 1]) at random in the
/// specimen (or in `region` (m), `(xmin, ymin, xmax, ymax)`), reproducibly from `seed`. Give the
/// size by exactly one of: `b2`, the semi-minor axis (m) of the paper's Table 4 at Ar = 0.5
/// (the pore keeps that area: b = b2 sqrt(Ar / 0.5)); `semi_minor`, b itself (m); or
/// `content` (-), the target pore content p of the specimen area.
///
/// Policies: `overlap="allow"` (pores may overlap) or `"reject"` (a candidate closer than
/// `min_gap` (m) to a placed pore is redrawn); `boundary="centre_inside"` (pores may cut the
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

/// Semi-minor axis (m) at aspect ratio `ar_target` (-) of a pore with the area of one of
/// semi-minor axis `b_ref` (m) at aspect ratio `ar_ref` (-) (eq 10 generalised):
/// `b_ref sqrt(ar_target / ar_ref)`.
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

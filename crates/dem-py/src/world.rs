//! The low-level engine: a `World` of disks, bonds and walls that Python builds and steps,
//! with its state as numpy arrays (float64, shape (n, 2) for vectors, SI units), JSON
//! checkpoints and VTK snapshots for ParaView.

use crate::arrays::to_python;
use crate::arrays::{bools, dvec, f64s, i64s, read_disks, strs, vec2s};
use crate::errors::{must_exist, OrRaise};
use crate::material::PyMaterial;
use crate::stepping::{crack_modes, STEP_CHUNK};
use dem_core::vtk::{write_snapshot, Encoding};
use dem_core::{DampingParams, Fixity, Material, Stepper, TimeStep, Wall, World, WorldConfig};
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::time::Instant;

/// A simulation state with its stepper. Build it (particles, bonds, walls), then `step(n)`.
/// Arrays returned are copies: changing them does not change the world.
///
/// `World(material=None, *, thickness=1.0, ...)`: an empty world of `material` (Table 2 if
/// `None`), `thickness` t (m), `local_damping` (-, PFC's alpha in [0, 1)),
/// `viscous_damping` (1/s), a fixed time step `dt` (s) or the automatic one (`dt=None`,
/// `safety` (-) times the critical step), `gravity` (m/s^2), `skin_fraction` (-, the
/// Verlet skin over the mean radius) and `runaway_fraction` (-, the displacement per step
/// over the radius that stops a run as a blow-up).
#[pyclass(module = "ceramdem", name = "World")]
pub struct PyWorld {
    /// The state.
    pub world: World,
    stepper: Stepper,
    /// True while this is a `Specimen.world` view nobody edited.
    view: bool,
}

impl PyWorld {
    /// Wraps a world with a fresh stepper.
    pub fn wrap(world: World) -> PyWorld {
        PyWorld { world, stepper: Stepper::new(), view: false }
    }

    /// A `Specimen.world` view of `world`.
    pub fn view(world: World) -> PyWorld {
        PyWorld { view: true, ..PyWorld::wrap(world) }
    }

    /// True while this is an unedited `Specimen.world` view.
    pub fn is_view(&self) -> bool {
        self.view
    }

    /// Called before every edit: a view being edited warns (deprecated) and stops being the
    /// specimen's view.
    fn editing(&mut self, py: Python<'_>) -> PyResult<()> {
        if self.view {
            let warning = py.get_type::<pyo3::exceptions::PyDeprecationWarning>();
            PyErr::warn(
                py,
                &warning,
                c"editing Specimen.world is deprecated: it is a shared read-only view since 0.5; \
                  call Specimen.world.copy() for a world of your own",
                2,
            )?;
            self.view = false;
        }
        Ok(())
    }
}

#[pymethods]
impl PyWorld {
    /// An empty world of `material` (Table 2 if `None`; a set's genesis material is not used
    /// here). `thickness` t (m), `local_damping` (-, PFC's alpha in [0, 1)),
    /// `viscous_damping` (1/s), a fixed time step `dt` (s) or the automatic one (`dt=None`,
    /// `safety` (-) times the critical step), `gravity` (m/s^2), `skin_fraction` (-, the
    /// Verlet skin over the mean radius) and `runaway_fraction` (-, the displacement per
    /// step over the radius that stops a run as a blow-up). Raises `ValueError` naming a
    /// field out of range.
    #[new]
    #[pyo3(signature = (material=None, *, thickness=1.0, local_damping=0.7, viscous_damping=0.0, dt=None, safety=0.8, gravity=(0.0, 0.0), skin_fraction=0.2, runaway_fraction=0.5))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        material: Option<PyRef<'_, PyMaterial>>,
        thickness: f64,
        local_damping: f64,
        viscous_damping: f64,
        dt: Option<f64>,
        safety: f64,
        gravity: (f64, f64),
        skin_fraction: f64,
        runaway_fraction: f64,
    ) -> PyResult<Self> {
        let material = material.map(|m| m.material).unwrap_or_else(Material::table2);
        let config = WorldConfig {
            thickness,
            damping: DampingParams { local: local_damping, viscous: viscous_damping },
            timestep: match dt {
                Some(dt) => TimeStep::Fixed(dt),
                None => TimeStep::Auto { safety },
            },
            skin_fraction,
            gravity: dvec(gravity),
            runaway_fraction,
        };
        Ok(PyWorld::wrap(World::new(material, config).or_raise()?))
    }

    /// Adds a disk of `radius` (m) at `x` (m), `y` (m); returns its index.
    fn add_particle(&mut self, py: Python<'_>, x: f64, y: f64, radius: f64) -> PyResult<u32> {
        self.editing(py)?;
        self.world.add_particle(dem_core::DVec2::new(x, y), radius).or_raise()
    }

    /// Adds disks at `positions` (an (n, 2) array, m) with `radii` (n,) (m); returns their
    /// indices. All or none are added: the input is checked first.
    fn add_particles<'py>(
        &mut self,
        py: Python<'py>,
        positions: PyArrayLike2<'py, f64, AllowTypeChange>,
        radii: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        self.editing(py)?;
        let (pos, r) = read_disks(&positions, &radii)?;
        let mut trial = self.world.clone();
        let mut out = Vec::with_capacity(pos.len());
        for (p, r) in pos.iter().zip(&r) {
            out.push(trial.add_particle(*p, *r).or_raise()? as i64);
        }
        self.world = trial;
        Ok(i64s(py, out.into_iter()))
    }

    /// Bonds every pair of particles within the material's bond gap; returns the number of
    /// new bonds.
    fn install_bonds(&mut self, py: Python<'_>) -> PyResult<usize> {
        self.editing(py)?;
        Ok(self.world.install_bonds())
    }

    /// Bonds particles `i` and `j`; returns False if they were bonded already.
    fn add_bond(&mut self, py: Python<'_>, i: usize, j: usize) -> PyResult<bool> {
        self.editing(py)?;
        self.world.add_bond(i, j).or_raise()
    }

    /// Adds a rigid segment wall from `p0` (m) to `p1` (m) moving at `velocity` (m/s), with its
    /// own `friction` coefficient (-) or the material's (`friction=None`); returns its index.
    /// Particles touch the side to the left of p0 -> p1.
    #[pyo3(signature = (p0, p1, velocity=(0.0, 0.0), friction=None))]
    fn add_wall(
        &mut self,
        p0: (f64, f64),
        p1: (f64, f64),
        velocity: (f64, f64),
        friction: Option<f64>,
        py: Python<'_>,
    ) -> PyResult<usize> {
        self.editing(py)?;
        let mut w = Wall::segment(dvec(p0), dvec(p1)).or_raise()?.with_velocity(dvec(velocity));
        if let Some(mu) = friction {
            w = w.with_friction(mu).or_raise()?;
        }
        w.validate().or_raise()?;
        self.world.add_wall(w).or_raise()
    }

    /// Sets the `velocity` (m/s) of wall `k`.
    fn set_wall_velocity(&mut self, py: Python<'_>, k: usize, velocity: (f64, f64)) -> PyResult<()> {
        self.editing(py)?;
        self.world.set_wall_velocity(k, dvec(velocity)).or_raise()
    }

    /// Sets the `velocity` (m/s) of particle `k`.
    fn set_velocity(&mut self, py: Python<'_>, k: usize, velocity: (f64, f64)) -> PyResult<()> {
        self.editing(py)?;
        self.world.set_velocity(k, dvec(velocity)).or_raise()
    }

    /// Sets the angular velocity `omega` (rad/s) of particle `k`.
    fn set_omega(&mut self, py: Python<'_>, k: usize, omega: f64) -> PyResult<()> {
        self.editing(py)?;
        self.world.set_omega(k, omega).or_raise()
    }

    /// Fixes (True) or frees the x, y and rotational velocity of particle `k`: a fixed
    /// degree of freedom keeps its velocity.
    #[pyo3(signature = (k, x=false, y=false, rotation=false))]
    fn set_fixity(&mut self, py: Python<'_>, k: usize, x: bool, y: bool, rotation: bool) -> PyResult<()> {
        self.editing(py)?;
        let mut f = Fixity::FREE;
        for (on, flag) in [(x, Fixity::X), (y, Fixity::Y), (rotation, Fixity::ROTATION)] {
            if on {
                f = f | flag;
            }
        }
        self.world.set_fixity(k, f).or_raise()
    }

    /// Advances `n` steps with the GIL released, checking for Ctrl-C (and other signals)
    /// every few milliseconds: an interrupt stops after a whole step, leaving the world
    /// consistent, and raises `KeyboardInterrupt`. Returns the steps taken.
    #[pyo3(signature = (n=1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<u64> {
        self.editing(py)?;
        let mut taken = 0u64;
        while taken < n {
            let (world, stepper) = (&mut self.world, &mut self.stepper);
            let r = py.detach(|| {
                let t0 = Instant::now();
                while taken < n {
                    stepper.step(world)?;
                    taken += 1;
                    if t0.elapsed() > STEP_CHUNK {
                        break;
                    }
                }
                Ok::<(), dem_core::CoreError>(())
            });
            r.or_raise()?;
            py.check_signals()?;
        }
        Ok(taken)
    }

    /// Number of particles.
    fn __len__(&self) -> usize {
        self.world.particles().len()
    }

    /// Positions (n, 2) (m).
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.particles().pos().iter().copied())
    }
    /// Velocities (n, 2) (m/s, half-step values of the leapfrog).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.particles().vel().iter().copied())
    }
    /// Forces of the last step (n, 2) (N).
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.particles().force().iter().copied())
    }
    /// Radii (n,) (m).
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.particles().radius().iter().copied())
    }
    /// Masses (n,) (kg).
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.particles().mass().iter().copied())
    }
    /// Rotation angles (n,) (rad).
    #[getter]
    fn angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.particles().angle().iter().copied())
    }
    /// Angular velocities (n,) (rad/s).
    #[getter]
    fn omegas<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.particles().omega().iter().copied())
    }
    /// Moments of the last step (n,) (N m).
    #[getter]
    fn moments<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.particles().moment().iter().copied())
    }

    /// Bonded particle pairs (m, 2) int64 (i < j), broken bonds included.
    #[getter]
    fn bond_pairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let b = self.world.bonds();
        let flat: Vec<i64> = b.iter().flat_map(|b| [b.i as i64, b.j as i64]).collect();
        PyArray1::from_vec(py, flat).reshape([b.len(), 2])
    }
    /// Bond normal forces (m,) (N, tension positive).
    #[getter]
    fn bond_normal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.bonds().iter().map(|b| b.normal))
    }
    /// Bond shear forces (m,) (N).
    #[getter]
    fn bond_shear<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.bonds().iter().map(|b| b.shear))
    }
    /// Bond bending moments (m,) (N m).
    #[getter]
    fn bond_moment<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.bonds().iter().map(|b| b.moment))
    }
    /// True for broken bonds (m,).
    #[getter]
    fn bond_broken<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        bools(py, self.world.bonds().iter().map(|b| b.broken))
    }
    /// Number of intact bonds.
    #[getter]
    fn intact_bonds(&self) -> usize {
        self.world.intact_bonds()
    }
    /// Bonds broken so far, `(tensile, shear)`.
    #[getter]
    fn broken_counts(&self) -> (u64, u64) {
        self.world.broken_counts()
    }
    /// Number of ball-ball contacts.
    #[getter]
    fn contact_count(&self) -> usize {
        self.world.contact_count()
    }

    /// Wall end points (k, 2, 2): `[k, 0]` is p0, `[k, 1]` p1 (m).
    #[getter]
    fn wall_points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = self.world.walls();
        let flat: Vec<f64> = w.iter().flat_map(|w| [w.p0.x, w.p0.y, w.p1.x, w.p1.y]).collect();
        Ok(PyArray1::from_vec(py, flat).reshape([w.len(), 2, 2])?.into_any())
    }
    /// Forces the particles exert on each wall in the last step (k, 2) (N).
    #[getter]
    fn wall_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.walls().iter().map(|w| w.force))
    }
    /// Wall displacements since creation (k, 2) (m).
    #[getter]
    fn wall_displacements<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.walls().iter().map(|w| w.displacement))
    }

    /// Microcrack midpoints (c, 2) (m), in the order the bonds broke.
    #[getter]
    fn crack_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        vec2s(py, self.world.cracks().iter().map(|c| c.midpoint))
    }
    /// Microcrack orientations (c,) (rad, crack line from +x, in (-pi/2, pi/2]).
    #[getter]
    fn crack_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, self.world.cracks().iter().map(|c| c.orientation))
    }
    /// Microcrack failure modes (c,) as str: 'tensile' or 'shear'.
    #[getter]
    fn crack_modes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        strs(py, crack_modes(self.world.cracks()))
    }

    /// The forces of the touching ball-ball contacts (for force chains), as a dict of arrays
    /// with one row per contact: `pairs` (m, 2) int64 particle indices `i < j`, `points`
    /// (m, 2) contact points (m), `normals` (m, 2) unit normals from `i` to `j`,
    /// `normal_force` (m,) (N, compression positive) and `shear_force` (m,) (N, along the
    /// normal turned by +90 degrees, on `j`). Forces per the world's thickness (1 m by
    /// default). Bonds carry their own forces (`bond_normal`, `bond_shear`, `bond_moment`).
    fn contact_forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = dem_core::contact_forces::contact_forces(&self.world);
        let pairs = numpy::ndarray::Array2::from_shape_fn((c.len(), 2), |(k, e)| {
            if e == 0 {
                c[k].i as i64
            } else {
                c[k].j as i64
            }
        });
        let d = PyDict::new(py);
        d.set_item("pairs", pairs.into_pyarray(py))?;
        d.set_item("points", vec2s(py, c.iter().map(|c| c.point)))?;
        d.set_item("normals", vec2s(py, c.iter().map(|c| c.normal)))?;
        d.set_item("normal_force", f64s(py, c.iter().map(|c| c.normal_force)))?;
        d.set_item("shear_force", f64s(py, c.iter().map(|c| c.shear_force)))?;
        Ok(d)
    }

    /// The Love-Weber stress of every particle (Pa, tension positive) as an (n, 3) array of
    /// `sigma_xx, sigma_yy, sigma_xy`, from its contacts, intact bonds and wall contacts over
    /// the disk's volume `pi R^2 t` (`dem_core::particle_stress`).
    fn particle_stresses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = dem_core::particle_stress::particle_stresses(&self.world);
        numpy::ndarray::Array2::from_shape_fn((s.len(), 3), |(k, e)| match e {
            0 => s[k].xx,
            1 => s[k].yy,
            _ => s[k].xy,
        })
        .into_pyarray(py)
    }

    /// Steps taken.
    #[getter]
    fn step_count(&self) -> u64 {
        self.world.clock().step
    }
    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.world.clock().time
    }
    /// Current time step (s); 0 before the first step.
    #[getter]
    fn dt(&self) -> f64 {
        self.world.clock().dt
    }
    /// The critical time step of the current configuration (s).
    fn critical_timestep(&self) -> f64 {
        self.world.critical_timestep()
    }
    /// Energies (J): kinetic, bond_strain, contact_strain, damping_dissipated, wall_work.
    #[getter]
    fn energies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.world.energies())
    }
    /// The world's material (a copy).
    #[getter]
    fn material(&self) -> PyMaterial {
        PyMaterial::plain(*self.world.material())
    }

    /// Raises `ValueError` if the state is inconsistent (array lengths, indices, radii,
    /// masses, material, configuration).
    fn check(&self) -> PyResult<()> {
        self.world.check().or_raise()
    }

    /// The whole state as JSON text; `World.from_json` continues bit-identically.
    fn to_json(&self) -> PyResult<String> {
        self.world.to_json().or_raise()
    }
    /// Reads a state written by `to_json`; raises `ValueError` if it is damaged.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(PyWorld::wrap(World::from_json(text).or_raise()?))
    }
    /// Writes the state atomically to `path` (JSON checkpoint).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.world.save(&path).or_raise()
    }
    /// Loads a checkpoint written by `save`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        must_exist(&path)?;
        Ok(PyWorld::wrap(World::load(&path).or_raise()?))
    }

    /// Writes a ParaView snapshot: `<directory>/<stem>_{particles,bonds,cracks,walls}.vtp`
    /// (VTK XML PolyData; base64 or `ascii`), creating the directory. Returns the paths.
    #[pyo3(signature = (directory, stem="snapshot", ascii=false))]
    fn write_vtk(&self, directory: PathBuf, stem: &str, ascii: bool) -> PyResult<Vec<PathBuf>> {
        std::fs::create_dir_all(&directory)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", directory.display())))?;
        let enc = if ascii { Encoding::Ascii } else { Encoding::Base64 };
        write_snapshot(&self.world, None, &directory, stem, enc).or_raise()
    }

    /// A copy (with a fresh stepper; stepping it gives the same results).
    fn copy(&self) -> Self {
        PyWorld::wrap(self.world.clone())
    }
    fn __copy__(&self) -> Self {
        self.copy()
    }
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.copy()
    }
    fn __repr__(&self) -> String {
        let c = self.world.clock();
        format!(
            "World({} particles, {} intact bonds, {} walls, step {}, t = {:e} s)",
            self.world.particles().len(),
            self.world.intact_bonds(),
            self.world.walls().len(),
            c.step,
            c.time
        )
    }
}

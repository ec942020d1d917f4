//! Materials: the micro-parameters of the contact law and the parallel bond (the paper's
//! Table 2 and the project's calibrated sets, which carry the "genesis" material their
//! specimens are packed with), as Python objects with attributes and JSON in and out.

use crate::errors::OrRaise;
use dem_core::{BondParams, ContactParams, Material};
use dem_study::specimen_material::{MaterialSet, SpecimenMaterial};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The shipped material sets by name, as JSON: the study library's compiled-in list.
use dem_study::specimen_material::SHIPPED_SETS as SHIPPED;

/// Applies `kwargs` to `target` one attribute at a time (each setter validates); unknown
/// names raise `TypeError` as `dataclasses.replace` does.
fn apply(target: &Bound<'_, PyAny>, names: &[&str], kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
    if let Some(kw) = kwargs {
        for (k, v) in kw.iter() {
            let key: String = k.extract()?;
            if !names.contains(&key.as_str()) {
                return Err(PyTypeError::new_err(format!(
                    "unexpected field '{key}' (fields: {})",
                    names.join(", ")
                )));
            }
            target.setattr(key.as_str(), v)?;
        }
    }
    Ok(())
}

/// Linear contact law (paper eq 4): effective modulus `emod` (Pa), normal-to-shear stiffness
/// ratio `kratio` (-), friction coefficient `friction` (-), dashpot damping ratios
/// `damp_normal` (-) and `damp_shear` (-, 0 = off). Immutable: make a changed copy with
/// `replace(**fields)`.
#[pyclass(module = "ceramdem", name = "ContactParams", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyContact(pub ContactParams);

const CONTACT_FIELDS: [&str; 5] = ["emod", "kratio", "friction", "damp_normal", "damp_shear"];

#[pymethods]
impl PyContact {
    /// Contact parameters; the defaults are Table 2's. Raises `ValueError` naming a field
    /// out of range.
    #[new]
    #[pyo3(signature = (emod=211e9, kratio=1.21, friction=0.7, damp_normal=0.0, damp_shear=0.0))]
    fn new(emod: f64, kratio: f64, friction: f64, damp_normal: f64, damp_shear: f64) -> PyResult<Self> {
        let c = ContactParams { emod, kratio, friction, damp_normal, damp_shear };
        c.validate().or_raise()?;
        Ok(PyContact(c))
    }

    /// Effective modulus `E*` (Pa).
    #[getter]
    fn emod(&self) -> f64 {
        self.0.emod
    }
    /// Normal-to-shear stiffness ratio `kappa*` (-).
    #[getter]
    fn kratio(&self) -> f64 {
        self.0.kratio
    }
    /// Coulomb friction coefficient (-).
    #[getter]
    fn friction(&self) -> f64 {
        self.0.friction
    }
    /// Normal critical damping ratio of the dashpot (-).
    #[getter]
    fn damp_normal(&self) -> f64 {
        self.0.damp_normal
    }
    /// Shear critical damping ratio of the dashpot (-).
    #[getter]
    fn damp_shear(&self) -> f64 {
        self.0.damp_shear
    }

    /// A copy with the given fields changed, validated.
    #[pyo3(signature = (**fields))]
    fn replace(&self, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let c = self.0;
        let get = |name: &str, v: f64| -> PyResult<f64> {
            match fields.map(|f| f.get_item(name)).transpose()?.flatten() {
                Some(x) => x.extract(),
                None => Ok(v),
            }
        };
        check_names(fields, &CONTACT_FIELDS)?;
        PyContact::new(
            get("emod", c.emod)?,
            get("kratio", c.kratio)?,
            get("friction", c.friction)?,
            get("damp_normal", c.damp_normal)?,
            get("damp_shear", c.damp_shear)?,
        )
    }

    fn __repr__(&self) -> String {
        let c = self.0;
        format!(
            "ContactParams(emod={:e}, kratio={}, friction={}, damp_normal={}, damp_shear={})",
            c.emod, c.kratio, c.friction, c.damp_normal, c.damp_shear
        )
    }
}

/// Linear parallel bond (paper eqs 5-8): modulus `emod` (Pa), stiffness ratio `kratio` (-),
/// tensile strength `tensile_strength` (Pa), cohesion `cohesion` (Pa), friction angle
/// `friction_angle` (rad), radius multiplier `radius_multiplier` (-, the bond radius over
/// the smaller disk's) and moment factor `moment_factor` (-, PFC's pb_mcf: the share of the
/// bending moment in the peak normal stress). Immutable: make a changed copy with
/// `replace(**fields)`.
#[pyclass(module = "ceramdem", name = "BondParams", frozen, eq)]
#[derive(Clone, PartialEq)]
pub struct PyBond(pub BondParams);

const BOND_FIELDS: [&str; 7] = [
    "emod",
    "kratio",
    "tensile_strength",
    "cohesion",
    "friction_angle",
    "radius_multiplier",
    "moment_factor",
];

fn check_names(fields: Option<&Bound<'_, PyDict>>, names: &[&str]) -> PyResult<()> {
    if let Some(f) = fields {
        for k in f.keys() {
            let key: String = k.extract()?;
            if !names.contains(&key.as_str()) {
                return Err(PyTypeError::new_err(format!(
                    "unexpected field '{key}' (fields: {})",
                    names.join(", ")
                )));
            }
        }
    }
    Ok(())
}

#[pymethods]
impl PyBond {
    /// Bond parameters; the defaults are Table 2's. Raises `ValueError` naming a field out
    /// of range.
    #[new]
    #[pyo3(signature = (emod=211e9, kratio=1.21, tensile_strength=7.8e8, cohesion=5e9, friction_angle=0.0, radius_multiplier=1.0, moment_factor=1.0))]
    fn new(
        emod: f64,
        kratio: f64,
        tensile_strength: f64,
        cohesion: f64,
        friction_angle: f64,
        radius_multiplier: f64,
        moment_factor: f64,
    ) -> PyResult<Self> {
        let b = BondParams {
            emod,
            kratio,
            tensile_strength,
            cohesion,
            friction_angle,
            radius_multiplier,
            moment_factor,
        };
        b.validate().or_raise()?;
        Ok(PyBond(b))
    }

    /// Bond effective modulus (Pa).
    #[getter]
    fn emod(&self) -> f64 {
        self.0.emod
    }
    /// Bond normal-to-shear stiffness ratio (-).
    #[getter]
    fn kratio(&self) -> f64 {
        self.0.kratio
    }
    /// Tensile strength `sigma_c` (Pa).
    #[getter]
    fn tensile_strength(&self) -> f64 {
        self.0.tensile_strength
    }
    /// Cohesion `c` of the shear strength (Pa).
    #[getter]
    fn cohesion(&self) -> f64 {
        self.0.cohesion
    }
    /// Friction angle `phi` of the shear strength (rad).
    #[getter]
    fn friction_angle(&self) -> f64 {
        self.0.friction_angle
    }
    /// Radius multiplier `lambda` (-).
    #[getter]
    fn radius_multiplier(&self) -> f64 {
        self.0.radius_multiplier
    }
    /// Moment-contribution factor `beta` (-).
    #[getter]
    fn moment_factor(&self) -> f64 {
        self.0.moment_factor
    }

    /// A copy with the given fields changed, validated.
    #[pyo3(signature = (**fields))]
    fn replace(&self, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        check_names(fields, &BOND_FIELDS)?;
        let b = self.0;
        let get = |name: &str, v: f64| -> PyResult<f64> {
            match fields.map(|f| f.get_item(name)).transpose()?.flatten() {
                Some(x) => x.extract(),
                None => Ok(v),
            }
        };
        PyBond::new(
            get("emod", b.emod)?,
            get("kratio", b.kratio)?,
            get("tensile_strength", b.tensile_strength)?,
            get("cohesion", b.cohesion)?,
            get("friction_angle", b.friction_angle)?,
            get("radius_multiplier", b.radius_multiplier)?,
            get("moment_factor", b.moment_factor)?,
        )
    }

    fn __repr__(&self) -> String {
        let b = self.0;
        format!(
            "BondParams(emod={:e}, kratio={}, tensile_strength={:e}, cohesion={:e}, friction_angle={}, \
             radius_multiplier={}, moment_factor={})",
            b.emod,
            b.kratio,
            b.tensile_strength,
            b.cohesion,
            b.friction_angle,
            b.radius_multiplier,
            b.moment_factor
        )
    }
}

/// A bonded-particle material: grain `density` (kg/m^3), `contact` and `bond` parameters and
/// the bond installation gap `bond_gap` (m, at resolution 1). A calibrated set also has a
/// `genesis` material: specimens are packed and bonded with it and then given this one
/// (keeping their strains), as the calibration measured them; `pack()` does that.
///
/// Every setter validates and raises `ValueError` naming the field.
#[pyclass(module = "ceramdem", name = "Material", eq)]
#[derive(Clone, PartialEq)]
pub struct PyMaterial {
    /// The micro-parameters.
    pub material: Material,
    /// The material specimens are packed with, if not `material`.
    pub genesis: Option<Material>,
    /// Name of a material set.
    pub name: Option<String>,
    /// Note of a material set.
    pub note: Option<String>,
}

impl PyMaterial {
    /// A plain material (no genesis, no name).
    pub fn plain(material: Material) -> PyMaterial {
        PyMaterial { material, genesis: None, name: None, note: None }
    }

    /// The material with its genesis material, as the specimen recipe takes it.
    pub fn specimen_material(&self) -> SpecimenMaterial {
        SpecimenMaterial { material: self.material, genesis: self.genesis }
    }

    fn parse(text: &str) -> PyResult<PyMaterial> {
        let this = match serde_json::from_str::<Material>(text) {
            Ok(material) => PyMaterial::plain(material),
            Err(as_material) => match serde_json::from_str::<MaterialSet>(text) {
                Ok(s) => PyMaterial {
                    material: s.material,
                    genesis: s.genesis,
                    name: Some(s.name),
                    note: Some(s.note),
                },
                Err(_) => {
                    return Err(PyValueError::new_err(format!(
                        "neither a Material nor a material set (name, note, material, genesis): {as_material}"
                    )))
                }
            },
        };
        for m in std::iter::once(&this.material).chain(this.genesis.as_ref()) {
            m.validate().or_raise()?;
        }
        Ok(this)
    }

    fn with(&mut self, change: impl FnOnce(&mut Material)) -> PyResult<()> {
        let mut m = self.material;
        change(&mut m);
        m.validate().or_raise()?;
        self.material = m;
        Ok(())
    }
}

const MATERIAL_FIELDS: [&str; 5] = ["density", "contact", "bond", "bond_gap", "genesis"];

#[pymethods]
impl PyMaterial {
    /// A material; the defaults are Table 2's. Raises `ValueError` naming a field out of
    /// range.
    #[new]
    #[pyo3(signature = (density=2600.0, contact=None, bond=None, bond_gap=2e-7, genesis=None))]
    fn new(
        density: f64,
        contact: Option<PyRef<'_, PyContact>>,
        bond: Option<PyRef<'_, PyBond>>,
        bond_gap: f64,
        genesis: Option<PyRef<'_, PyMaterial>>,
    ) -> PyResult<Self> {
        let t2 = Material::table2();
        let m = Material {
            density,
            contact: contact.map(|c| c.0).unwrap_or(t2.contact),
            bond: bond.map(|b| b.0).unwrap_or(t2.bond),
            bond_gap,
        };
        m.validate().or_raise()?;
        Ok(PyMaterial { material: m, genesis: genesis.map(|g| g.material), name: None, note: None })
    }

    /// The paper's Table 2 micro-parameters for SiC.
    #[staticmethod]
    fn table2() -> Self {
        PyMaterial::plain(Material::table2())
    }

    /// The project's calibrated set, `calibrated-f2` under its old name `calibrated`
    /// (`studies/materials/calibrated-f2.json`), with its genesis
    /// material (Table 2).
    #[staticmethod]
    fn calibrated() -> PyResult<Self> {
        PyMaterial::shipped("calibrated")
    }

    /// The set calibrated at resolution 2 (`calibrated-f2.json`).
    #[staticmethod]
    fn calibrated_f2() -> PyResult<Self> {
        PyMaterial::shipped("calibrated-f2")
    }

    /// The set calibrated at resolution 4 (`calibrated-f4.json`).
    #[staticmethod]
    fn calibrated_f4() -> PyResult<Self> {
        PyMaterial::shipped("calibrated-f4")
    }

    /// The set calibrated with the shear targets (`calibrated-shear.json`).
    #[staticmethod]
    fn calibrated_shear() -> PyResult<Self> {
        PyMaterial::shipped("calibrated-shear")
    }

    /// A shipped set by name: `table2`, `calibrated-f2`, `calibrated-f4`, `calibrated-shear`,
    /// or `calibrated`, the old name of `calibrated-f2`.
    #[staticmethod]
    fn shipped(name: &str) -> PyResult<Self> {
        if name == "table2" {
            return Ok(PyMaterial::table2());
        }
        let name = dem_study::specimen_material::canonical_set_name(name);
        match SHIPPED.iter().find(|(n, _)| *n == name) {
            Some((_, text)) => PyMaterial::parse(text),
            None => Err(PyValueError::new_err(format!(
                "invalid material name = '{name}': allowed table2, {}",
                SHIPPED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
            ))),
        }
    }

    /// The names `shipped()` accepts.
    #[staticmethod]
    fn shipped_names() -> Vec<&'static str> {
        std::iter::once("table2")
            .chain(SHIPPED.iter().map(|(n, _)| *n))
            .chain(dem_study::specimen_material::SET_ALIASES.iter().map(|(alias, _)| *alias))
            .collect()
    }

    /// Reads a `Material` JSON object or a material set (`name`, `note`, `material`,
    /// `genesis`), validating every material; raises `ValueError`.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        PyMaterial::parse(text)
    }

    /// JSON text: a `Material` object, or a material set if this material has a genesis
    /// material or a name (the form `from_json` and `cargo xtask lab --material` read).
    fn to_json(&self) -> PyResult<String> {
        let r = if self.genesis.is_some() || self.name.is_some() {
            serde_json::to_string_pretty(&MaterialSet {
                name: self.name.clone().unwrap_or_default(),
                note: self.note.clone().unwrap_or_default(),
                material: self.material,
                genesis: self.genesis,
            })
        } else {
            serde_json::to_string_pretty(&self.material)
        };
        r.map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Raises `ValueError` if a field is out of range (setters already check).
    fn validate(&self) -> PyResult<()> {
        self.material.validate().or_raise()?;
        if let Some(g) = &self.genesis {
            g.validate().or_raise()?;
        }
        Ok(())
    }

    /// A copy with the given fields (`density`, `contact`, `bond`, `bond_gap`, `genesis`)
    /// changed.
    #[pyo3(signature = (**fields))]
    fn replace(slf: &Bound<'_, Self>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Py<Self>> {
        let copy = Py::new(slf.py(), slf.borrow().clone())?;
        apply(copy.bind(slf.py()).as_any(), &MATERIAL_FIELDS, fields)?;
        Ok(copy)
    }

    /// Grain density (kg/m^3).
    #[getter]
    fn get_density(&self) -> f64 {
        self.material.density
    }
    #[setter]
    fn set_density(&mut self, v: f64) -> PyResult<()> {
        self.with(|m| m.density = v)
    }

    /// Largest surface gap at which a bond is installed (m, at resolution 1: a specimen
    /// packed at resolution F bonds within F times this gap).
    #[getter]
    fn get_bond_gap(&self) -> f64 {
        self.material.bond_gap
    }
    #[setter]
    fn set_bond_gap(&mut self, v: f64) -> PyResult<()> {
        self.with(|m| m.bond_gap = v)
    }

    /// Contact law parameters (an immutable `ContactParams`; assign a new one to change).
    #[getter]
    fn get_contact(&self) -> PyContact {
        PyContact(self.material.contact)
    }
    #[setter]
    fn set_contact(&mut self, c: PyRef<'_, PyContact>) -> PyResult<()> {
        let c = c.0;
        self.with(|m| m.contact = c)
    }

    /// Parallel bond parameters (an immutable `BondParams`; assign a new one to change).
    #[getter]
    fn get_bond(&self) -> PyBond {
        PyBond(self.material.bond)
    }
    #[setter]
    fn set_bond(&mut self, b: PyRef<'_, PyBond>) -> PyResult<()> {
        let b = b.0;
        self.with(|m| m.bond = b)
    }

    /// The material specimens are packed and bonded with before they are given this one
    /// (a copy), or `None`: packed with this material.
    #[getter]
    fn get_genesis(&self) -> Option<PyMaterial> {
        self.genesis.map(PyMaterial::plain)
    }
    #[setter]
    fn set_genesis(&mut self, g: Option<PyRef<'_, PyMaterial>>) -> PyResult<()> {
        let g = g.map(|g| g.material);
        if let Some(g) = &g {
            g.validate().or_raise()?;
        }
        self.genesis = g;
        Ok(())
    }

    /// Name of a material set (`None` for a plain material).
    #[getter]
    fn get_name(&self) -> Option<String> {
        self.name.clone()
    }
    #[setter]
    fn set_name(&mut self, v: Option<String>) {
        self.name = v;
    }

    /// Note of a material set: how it was obtained (`None` for a plain material).
    #[getter]
    fn get_note(&self) -> Option<String> {
        self.note.clone()
    }
    #[setter]
    fn set_note(&mut self, v: Option<String>) {
        self.note = v;
    }

    fn __repr__(&self) -> String {
        let m = &self.material;
        let name = self.name.as_deref().map(|n| format!("name={n:?}, ")).unwrap_or_default();
        format!(
            "Material({name}density={}, contact.emod={:e}, bond.emod={:e}, bond.tensile_strength={:e}, \
             bond_gap={:e}{})",
            m.density,
            m.contact.emod,
            m.bond.emod,
            m.bond.tensile_strength,
            m.bond_gap,
            if self.genesis.is_some() { ", genesis=..." } else { "" }
        )
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }
}

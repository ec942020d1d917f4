//! Linear parallel bond (paper eqs 5-8, PFC's `linearpbond`): incremental normal force, shear
//! force and bending moment of a cemented patch of radius `Rbar` between two disks, with
//! tensile and Coulomb-shear failure. Pure functions and the types of their inputs and
//! results; the bond record and its microcrack ([`Bond`], [`BreakEvent`]) are at the crate
//! root, the bond list and break bookkeeping live in the [`World`](crate::World).

use crate::bond_record::{Bond, BreakEvent, BreakMode};
use crate::kinematics::{PairForce, PairFrame};
use crate::params::BondParams;
use glam::DVec2;

/// `1/3`, so that the second moment of area costs a multiplication, not a division.
pub(crate) const THIRD: f64 = 1.0 / 3.0;

/// Cross-section properties and stiffnesses of one bond (2D, thickness `t`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondSection {
    /// Bond radius `Rbar = lambda min(R1, R2)` (m).
    pub radius: f64,
    /// Area `Abar = 2 Rbar t` (m^2).
    pub area: f64,
    /// Second moment `Ibar = (2/3) Rbar^3 t` (m^4).
    pub inertia: f64,
    /// Normal stiffness `kn_bar = Ebar* / (R1 + R2)` (Pa/m).
    pub kn: f64,
    /// Shear stiffness `ks_bar = kn_bar / kappabar*` (Pa/m).
    pub ks: f64,
}

impl BondSection {
    /// Section of a bond between disks of radii `ri`, `rj` (deformability method).
    #[inline]
    pub fn new(p: &BondParams, ri: f64, rj: f64, thickness: f64) -> BondSection {
        let radius = p.radius_multiplier * ri.min(rj);
        let kn = p.emod / (ri + rj);
        let area = 2.0 * radius * thickness;
        BondSection { radius, area, inertia: area * radius * radius * THIRD, kn, ks: kn / p.kratio }
    }
}

/// Peak stresses of a bond (eq 8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondStress {
    /// Peak normal stress `Fn/A + beta |Mb| Rbar / I` (Pa), tension positive.
    pub sigma: f64,
    /// Shear stress `|Fs| / A` (Pa).
    pub tau: f64,
    /// Shear strength `c - (Fn/A) tan(phi)` at the current normal stress (Pa).
    pub tau_strength: f64,
}

/// The bond law prepared for stepping: [`BondParams`] with derived constants hoisted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondLaw {
    /// The parameters it was built from.
    pub params: BondParams,
    /// `tan(phi)`.
    pub tan_phi: f64,
    /// `1 / kappabar*`.
    pub inv_kratio: f64,
}

impl BondLaw {
    /// Prepares `params` (assumed validated).
    pub fn new(params: BondParams) -> BondLaw {
        BondLaw { params, tan_phi: params.friction_angle.tan(), inv_kratio: 1.0 / params.kratio }
    }

    /// [`BondSection::new`] from `min(R1, R2)` and a precomputed `1 / (R1 + R2)`.
    #[inline]
    pub fn section(&self, r_small: f64, inv_sum: f64, thickness: f64) -> BondSection {
        let radius = self.params.radius_multiplier * r_small;
        let kn = self.params.emod * inv_sum;
        let area = 2.0 * radius * thickness;
        BondSection { radius, area, inertia: area * radius * radius * THIRD, kn, ks: kn * self.inv_kratio }
    }
}

/// Peak stresses of a bond state on a section (eq 8).
#[inline]
pub fn bond_stress(law: &BondLaw, s: &BondSection, normal: f64, shear: f64, moment: f64) -> BondStress {
    let inv_area = 1.0 / s.area;
    let sigma_n = normal * inv_area;
    BondStress {
        sigma: sigma_n + law.params.moment_factor * moment.abs() * s.radius / s.inertia,
        tau: shear.abs() * inv_area,
        tau_strength: law.params.cohesion - sigma_n * law.tan_phi,
    }
}

/// Failure check of eq 8: tensile first (as PFC), then shear; `None` while intact.
/// Evaluated without divisions: `sigma >= sigma_c` is `Fn R + 3 beta |Mb| >= sigma_c A R`
/// (since `A R / I = 3 / R`), and `tau >= tau_c` is `|Fs| >= c A - Fn tan(phi)`.
#[inline]
pub fn failure(law: &BondLaw, s: &BondSection, normal: f64, shear: f64, moment: f64) -> Option<BreakMode> {
    let p = &law.params;
    if normal * s.radius + 3.0 * p.moment_factor * moment.abs() >= p.tensile_strength * s.area * s.radius {
        Some(BreakMode::Tensile)
    } else if shear.abs() >= p.cohesion * s.area - normal * law.tan_phi {
        Some(BreakMode::Shear)
    } else {
        None
    }
}

/// Result of one bond update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BondUpdate {
    /// Force and moments on the pair this step (zero if the bond broke).
    pub force: PairForce,
    /// New normal force, shear force and moment (the state before zeroing if it broke).
    pub normal: f64,
    /// New shear force on `j`.
    pub shear: f64,
    /// New bending moment on `j`.
    pub moment: f64,
    /// The failure that happened in this update, if any.
    pub broke: Option<BreakMode>,
}

/// The bond update (eqs 6-7) for one step, then the failure check (eq 8). Increments:
/// `dn = v_rel . n dt` (opening positive), `ds = v_rel . t dt`, `dtheta = (w_j - w_i) dt`;
/// `Fn += kn A dn`, `Fs -= ks A ds`, `Mb -= kn I dtheta`. The force on `j` is
/// `-Fn n + Fs t` plus the couple `Mb`. Storing `Fs` as the component along the current
/// tangent rotates it with the pair, which is exact in 2D (objectivity).
/// A bond that breaks carries no load from this step on.
#[inline]
pub fn update_bond(
    law: &BondLaw,
    s: &BondSection,
    frame: &PairFrame,
    state: (f64, f64, f64),
    relative_velocity: DVec2,
    relative_omega: f64,
    dt: f64,
) -> BondUpdate {
    let (mut normal, mut shear, mut moment) = state;
    normal += s.kn * s.area * relative_velocity.dot(frame.normal) * dt;
    shear -= s.ks * s.area * relative_velocity.dot(frame.tangent) * dt;
    moment -= s.kn * s.inertia * relative_omega * dt;
    let broke = failure(law, s, normal, shear, moment);
    let force = if broke.is_some() {
        PairForce::default()
    } else {
        PairForce::from_components(frame, -normal, shear, moment)
    };
    BondUpdate { force, normal, shear, moment, broke }
}

/// Strain energy of a bond: `Fn^2/(2 kn A) + Fs^2/(2 ks A) + Mb^2/(2 kn I)` (J).
#[inline]
pub fn bond_strain_energy(s: &BondSection, normal: f64, shear: f64, moment: f64) -> f64 {
    0.5 * normal * normal / (s.kn * s.area)
        + 0.5 * shear * shear / (s.ks * s.area)
        + 0.5 * moment * moment / (s.kn * s.inertia)
}

// A failed bond's microcrack is built here, beside the law that breaks it and the angle
// convention of its orientation (`line_angle`).
impl BreakEvent {
    /// The microcrack of bond number `bond` (record `b`), broken in `mode` at the contact
    /// point `midpoint`, along the contact tangent `tangent`, with the bond's section radius
    /// `radius` (length `2 Rbar`). Step and time are 0 until the world records it.
    pub(crate) fn new(
        bond: u32,
        b: &Bond,
        midpoint: DVec2,
        tangent: DVec2,
        radius: f64,
        mode: BreakMode,
    ) -> Self {
        BreakEvent {
            bond,
            i: b.i,
            j: b.j,
            step: 0,
            time: 0.0,
            midpoint,
            orientation: line_angle(tangent),
            length: 2.0 * radius,
            mode,
        }
    }
}

/// Angle of a line with direction `dir`, folded into `(-pi/2, pi/2]`.
pub fn line_angle(dir: DVec2) -> f64 {
    let mut a = dir.y.atan2(dir.x);
    if a > std::f64::consts::FRAC_PI_2 {
        a -= std::f64::consts::PI;
    } else if a <= -std::f64::consts::FRAC_PI_2 {
        a += std::f64::consts::PI;
    }
    a
}

//! The static solve: load steps from the world's state, each a sparse Cholesky solve of the
//! tangent stiffness with the contact states updated by an active-set loop (open contacts
//! drop out, closing gaps join, sliding contacts carry `mu Fn` and no shear stiffness).

use crate::checks::{check_constraints, find_floating, unsupported_bodies, RowView};
use crate::error::{Result, StaticError};
use crate::network::{links, Body, Link};
use dem_core::{DVec2, Fixity, World};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::{Argsort, Pair, SparseColMat, SymbolicSparseColMat};
use faer::{Mat, Side};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How the contacts follow the load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactMode {
    /// The initial tangent: every ball-ball contact touching (to 1e-9 of a radius) or in
    /// compression at the start sticks (a frictionless one slides) for the whole solve, and
    /// the gaps between disks stay open. Ball-wall contacts, the boundary conditions, follow
    /// the load as in [`ContactMode::ActiveSet`].
    InitialTangent,
    /// Contacts follow the load: starting from the same states as the initial tangent, an
    /// active-set loop per load step opens contacts whose normal force would turn tensile,
    /// closes gaps that would overlap, and lets a contact slide when its shear force would
    /// exceed `mu Fn`.
    ActiveSet,
}

/// Settings of a static solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StaticOptions {
    /// How the contacts follow the load.
    pub contacts: ContactMode,
    /// Surface gap below which a ball-ball or ball-wall pair is a contact candidate, as a
    /// multiple of the mean particle radius (default 0.1: far more than a gap closes at
    /// the strains of an elastic test).
    pub contact_range: f64,
    /// Largest number of active-set iterations in one load step.
    pub max_iterations: usize,
    /// A sliding contact's force has converged when it changes by less than this fraction
    /// of the largest contact normal force; a contact changes its state only when the
    /// condition for the new state holds by more than this fraction of that force (a band
    /// that keeps contacts at the very edge of a state from flipping back and forth while the
    /// sliding forces settle).
    pub tolerance: f64,
    /// What to do with particles that nothing holds at the start (rattlers).
    pub floating: FloatingPolicy,
}

/// What a static solve does with a particle that no bond or contact holds at the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FloatingPolicy {
    /// Stop with [`StaticError::FloatingParticles`], naming them.
    Error,
    /// Hold its free degrees of freedom in place (a rattler carries no load, so the
    /// response is that of the rest); [`StaticRun::floating_held`] lists them. A body cut
    /// off from every support gets one degree of freedom held per free rigid motion
    /// (sideways translation, rotation), or, when it is free to move along y (it touches
    /// one platen or none), is held whole and its links removed, since it carries no load
    /// ([`StaticRun::pinned_bodies`] counts both).
    Hold,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            contacts: ContactMode::ActiveSet,
            contact_range: 0.1,
            max_iterations: 60,
            tolerance: 1e-6,
            floating: FloatingPolicy::Error,
        }
    }
}

impl StaticOptions {
    /// Checks every field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, allowed| Err(StaticError::InvalidParameter { field, value, allowed });
        if !(self.contact_range > 0.0 && self.contact_range <= 1.0) {
            return bad("contact_range", self.contact_range, "in (0, 1] mean radii");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, ">= 1");
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return bad("tolerance", self.tolerance, "in (0, 1)");
        }
        Ok(())
    }
}

/// An external force and moment on one particle (N, N m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointLoad {
    /// Particle index.
    pub particle: usize,
    /// Force (N).
    pub force: DVec2,
    /// Moment (N m).
    pub moment: f64,
}

/// A prescribed displacement and rotation of a particle whose degrees of freedom are held.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ParticleDisplacement {
    /// Particle index.
    pub particle: usize,
    /// Displacement (m); a component applies only if that degree of freedom is held.
    pub displacement: DVec2,
    /// Rotation (rad); applies only if the rotation is held.
    pub rotation: f64,
}

/// The total load of a step, measured from the world's state: wall displacements (one per
/// wall, or empty for none), prescribed displacements of held particles, and point loads.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Load {
    /// Displacement of each wall (m); empty: every wall stays.
    pub wall_displacement: Vec<DVec2>,
    /// Displacements of held particles (held degrees of freedom not listed stay at 0).
    pub particle_displacement: Vec<ParticleDisplacement>,
    /// External forces on particles.
    pub point_loads: Vec<PointLoad>,
}

impl Load {
    /// This load scaled by `f` (a fraction of a load ramp).
    pub fn scaled(&self, f: f64) -> Load {
        Load {
            wall_displacement: self.wall_displacement.iter().map(|&d| d * f).collect(),
            particle_displacement: self
                .particle_displacement
                .iter()
                .map(|p| ParticleDisplacement {
                    displacement: p.displacement * f,
                    rotation: p.rotation * f,
                    ..*p
                })
                .collect(),
            point_loads: self
                .point_loads
                .iter()
                .map(|p| PointLoad { particle: p.particle, force: p.force * f, moment: p.moment * f })
                .collect(),
        }
    }
}

/// The state of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ContactState {
    /// Apart (or opened): no force.
    Open,
    /// In contact, shear spring active.
    Stick,
    /// In contact and sliding: shear force `mu Fn`, no shear stiffness.
    Slip,
}

/// What one load step did.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepReport {
    /// Load step number (1-based).
    pub step: usize,
    /// Linear solves (active-set iterations) of this step.
    pub iterations: usize,
    /// Numeric factorisations of this step: an iteration whose matrix equals the previous
    /// one (no contact changed its state) reuses that factorisation.
    pub factorisations: usize,
    /// Contacts open, sticking and sliding at the end of the step.
    pub contacts: (usize, usize, usize),
    /// Contacts that cycled between two states and were kept in the last one (see
    /// [`StaticRun::solve`]).
    pub cycling: usize,
    /// Wall-clock seconds of the step.
    pub seconds: f64,
}

/// Force and moment of one bond after a solve, in dem-core's convention ([`dem_core::Bond`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondForce {
    /// Index in the world's bond list.
    pub bond: usize,
    /// Normal force `Fn_bar` (N), tension positive.
    pub normal: f64,
    /// Shear force on `j` along the tangent (N).
    pub shear: f64,
    /// Bending moment on `j` (N m).
    pub moment: f64,
}

/// Force of one contact after a solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactForce {
    /// First body: a particle index, or `None` for a wall (see `wall`).
    pub i: Option<usize>,
    /// Wall index for a ball-wall contact.
    pub wall: Option<usize>,
    /// Particle `j`.
    pub j: usize,
    /// Normal force (N), compression positive.
    pub normal: f64,
    /// Shear force on `j` along the tangent (N).
    pub shear: f64,
    /// Its state.
    pub state: ContactState,
}

/// Per contact: its state and forces now, and the shear state at the start of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContactTrack {
    state: ContactState,
    /// State changes in this load step.
    flips: u32,
    normal: f64,
    shear: f64,
    shear_at_start: f64,
    shear_deformation_at_start: f64,
}

impl ContactTrack {
    /// The contact's state and forces after an active-set iteration, from its trial normal
    /// force and its trial shear force if it stuck (`stick_shear`); `follows`: whether its
    /// state may change in this mode. Returns the new track and, if it kept sliding, how far
    /// its sliding force moved.
    fn next(
        self,
        normal: f64,
        stick_shear: f64,
        friction: f64,
        band: f64,
        follows: bool,
    ) -> (ContactTrack, Option<f64>) {
        let t = self;
        // Opening, closing and starting to slide need a margin of `band`; a sliding
        // contact whose shear force falls below the limit sticks at once (it may
        // otherwise keep reversing its direction).
        let open_margin = if t.state == ContactState::Open { band } else { -band };
        let stick_margin = if t.state == ContactState::Stick { band } else { 0.0 };
        let state = if !follows {
            t.state
        } else if normal <= open_margin {
            ContactState::Open
        } else if friction > 0.0 && stick_shear.abs() <= friction * normal + stick_margin {
            ContactState::Stick
        } else {
            ContactState::Slip
        };
        // A contact that has changed its state or reversed its sliding `FLIP_LIMIT` times
        // in this step (cycling between two states that each call for the other) keeps
        // its state; kept sliding, it also keeps its sliding direction (its trial force
        // may point either way, and following it would reverse the sliding force with
        // every solve).
        let frozen = t.flips >= FLIP_LIMIT;
        let state = if state != t.state && frozen { t.state } else { state };
        let direction =
            if frozen && t.state == ContactState::Slip && t.shear != 0.0 { t.shear } else { stick_shear };
        let (normal, shear) = match state {
            ContactState::Open => (0.0, 0.0),
            ContactState::Stick => (normal, stick_shear),
            ContactState::Slip => (normal, (friction * normal).copysign(direction)),
        };
        let mut flips = t.flips;
        let mut sliding_change = None;
        if state != t.state {
            flips += 1;
        } else if state == ContactState::Slip {
            sliding_change = Some((shear - t.shear).abs());
            // A reversal of the sliding direction counts as a flip too: a contact with a
            // near-zero trial shear may otherwise reverse with every solve and never settle.
            if shear * t.shear < 0.0 {
                flips += 1;
            }
        }
        (ContactTrack { state, flips, normal, shear, ..t }, sliding_change)
    }
}

/// A static solve in progress on a world: the network at the world's geometry, the free
/// degrees of freedom, the symbolic factorisation (shared by every solve) and the state
/// reached by the load steps so far. The world itself is not changed.
pub struct StaticRun<'w> {
    world: &'w World,
    options: StaticOptions,
    links: Vec<Link>,
    /// Local-to-global degrees of freedom per link (`3 k + c`, `None`: prescribed).
    link_dofs: Vec<[Option<usize>; 6]>,
    /// Free number of each global degree of freedom (`None`: held).
    free: Vec<Option<usize>>,
    held: Vec<bool>,
    free_count: usize,
    pattern: SymbolicSparseColMat<usize>,
    argsort: Argsort<usize>,
    /// The factorisation's storage, made at the first solve and reused by every other.
    factor: Option<Factor>,
    /// Displacement and rotation of every particle: `[ux, uy, th]` per particle.
    u: Vec<f64>,
    /// `u` at the start of the last load step and the size of that step's prescribed
    /// displacement increment (for the prediction of the next step's contact states).
    last_step: Option<(Vec<f64>, f64)>,
    walls: Vec<DVec2>,
    contacts: Vec<Option<ContactTrack>>,
    steps: Vec<StepReport>,
    floating: Vec<usize>,
    pinned_bodies: usize,
}

/// The springs of a link in one iteration: stiffness and constant of the normal, shear and
/// rotation rows (generalized stress `s = c + k e`).
#[derive(Debug, Clone, Copy, Default)]
struct Springs {
    k: [f64; 3],
    c: [f64; 3],
}

impl<'w> StaticRun<'w> {
    /// Prepares a static solve of `world` with `held` degrees of freedom in addition to the
    /// particles' own fixities (held degrees of freedom keep zero displacement unless a
    /// [`Load`] prescribes one).
    pub fn new(world: &'w World, options: StaticOptions, held: &[(usize, Fixity)]) -> Result<StaticRun<'w>> {
        options.validate()?;
        let p = world.particles();
        let n = p.len();
        if n == 0 {
            return Err(StaticError::InvalidParameter { field: "particles", value: 0.0, allowed: ">= 1" });
        }
        let mut held_dof = vec![false; 3 * n];
        for (k, f) in p.fixity().iter().enumerate() {
            mark(&mut held_dof, k, *f);
        }
        for &(k, f) in held {
            if k >= n {
                return Err(StaticError::IndexOutOfRange { what: "particle", index: k, len: n });
            }
            mark(&mut held_dof, k, f);
        }
        let range = options.contact_range * p.mean_radius();
        let links = links(world, range);
        let contacts: Vec<Option<ContactTrack>> = links
            .iter()
            .map(|l| {
                l.contact.map(|c| {
                    let touching = c.overlap > -1e-9 * world.particles().radius()[l.j];
                    // Touching (to rounding) counts as in contact; the active set opens a
                    // contact that the load pulls apart.
                    let in_contact = touching;
                    let state = match (in_contact, c.friction > 0.0) {
                        (false, _) => ContactState::Open,
                        (true, true) => ContactState::Stick,
                        (true, false) => ContactState::Slip,
                    };
                    let normal = if in_contact { c.normal * c.overlap } else { 0.0 };
                    let shear = if in_contact { c.initial_shear } else { 0.0 };
                    ContactTrack {
                        state,
                        flips: 0,
                        normal,
                        shear,
                        shear_at_start: shear,
                        shear_deformation_at_start: 0.0,
                    }
                })
            })
            .collect();
        // Floating particles (rattlers) under the initial springs: held in place, or left to
        // the check before the first solve, which names them.
        let mut floating: Vec<usize> = Vec::new();
        let mut pinned_bodies = 0;
        let mut passive = vec![false; n];
        if options.floating == FloatingPolicy::Hold {
            let springs: Vec<Springs> =
                links.iter().zip(&contacts).map(|(l, t)| link_springs(l, *t)).collect();
            let rows_with = |held: &[bool]| {
                let dofs: Vec<[Option<usize>; 6]> = links.iter().map(|l| dofs_of(l, held)).collect();
                let mut rows = Vec::with_capacity(3 * links.len());
                for (l, link) in links.iter().enumerate() {
                    let r = &link.rows;
                    for (m, coefficients) in [r.normal, r.shear, r.rotation].into_iter().enumerate() {
                        rows.push((dofs[l], coefficients, springs[l].k[m]));
                    }
                }
                rows
            };
            let rows = rows_with(&held_dof);
            let (loose, spinning) = find_floating(
                rows.iter().map(|(dofs, coefficients, stiffness)| RowView {
                    dofs,
                    coefficients,
                    stiffness: *stiffness,
                }),
                &held_dof,
                p.radius(),
            );
            // A rattler carries no load: held in place with its contacts removed, so that
            // disks closing on it under load do not press against a fixed point.
            for &k in &loose {
                mark(&mut held_dof, k, Fixity::ALL);
                passive[k] = true;
            }
            for &k in &spinning {
                mark(&mut held_dof, k, Fixity::ROTATION);
            }
            floating = loose.iter().chain(&spinning).copied().collect();
            floating.sort_unstable();
            // Bodies cut off from every support (islands between pores and an edge): one
            // degree of freedom held per free rigid motion, at the particle nearest the
            // body's centroid.
            for _ in 0..3 {
                let rows = rows_with(&held_dof);
                let bodies = unsupported_bodies(
                    rows.iter().map(|(dofs, coefficients, stiffness)| RowView {
                        dofs,
                        coefficients,
                        stiffness: *stiffness,
                    }),
                    &held_dof,
                    p.pos(),
                    p.radius(),
                )?;
                if bodies.is_empty() {
                    break;
                }
                for (members, axis) in bodies {
                    let c = members.iter().map(|&k| p.pos()[k]).sum::<DVec2>() / members.len() as f64;
                    let k = *members
                        .iter()
                        .min_by(|&&a, &&b| p.pos()[a].distance(c).total_cmp(&p.pos()[b].distance(c)))
                        .expect("a body has particles");
                    if axis == 1 {
                        // Free to move along y (it touches one platen or none): such a body
                        // would ride on a platen without carrying load, so it takes no part.
                        for &m in &members {
                            mark(&mut held_dof, m, Fixity::ALL);
                            passive[m] = true;
                        }
                    } else {
                        mark(&mut held_dof, k, [Fixity::X, Fixity::Y, Fixity::ROTATION][axis]);
                    }
                    pinned_bodies += 1;
                }
            }
        }
        // The links of bodies that take no part carry nothing.
        let (mut links, mut contacts) = (links, contacts);
        for (link, track) in links.iter_mut().zip(contacts.iter_mut()) {
            let i_passive = matches!(link.i, Body::Particle(i) if passive[i]);
            if passive[link.j] || i_passive {
                link.contact = None;
                link.bond = None;
                *track = None;
            }
        }
        let mut free = vec![None; 3 * n];
        let mut free_count = 0;
        for (d, h) in held_dof.iter().enumerate() {
            if !h {
                free[d] = Some(free_count);
                free_count += 1;
            }
        }
        let link_dofs: Vec<[Option<usize>; 6]> = links.iter().map(|l| dofs_of(l, &held_dof)).collect();
        // The pattern: every free-free entry of every link (upper triangle), whatever its state.
        let mut index = Vec::new();
        for d in &link_dofs {
            for a in 0..6 {
                for b in a..6 {
                    if let (Some(x), Some(y)) = (d[a], d[b]) {
                        let (x, y) = (free[x].expect("free"), free[y].expect("free"));
                        index.push(Pair { row: x.min(y), col: x.max(y) });
                    }
                }
            }
        }
        for f in 0..free_count {
            index.push(Pair { row: f, col: f });
        }
        let (pattern, argsort) = SymbolicSparseColMat::try_new_from_indices(free_count, free_count, &index)
            .map_err(|e| StaticError::Solver(format!("{e:?}")))?;
        Ok(StaticRun {
            world,
            options,
            links,
            link_dofs,
            free,
            held: held_dof,
            free_count,
            pattern,
            argsort,
            factor: None,
            u: vec![0.0; 3 * n],
            last_step: None,
            walls: vec![DVec2::ZERO; world.walls().len()],
            contacts,
            steps: Vec::new(),
            floating,
            pinned_bodies,
        })
    }

    /// Floating particles held in place by [`FloatingPolicy::Hold`], in index order.
    pub fn floating_held(&self) -> &[usize] {
        &self.floating
    }

    /// Rigid motions of unsupported bodies held by [`FloatingPolicy::Hold`] (one degree of
    /// freedom each).
    pub fn pinned_bodies(&self) -> usize {
        self.pinned_bodies
    }

    /// Free degrees of freedom.
    pub fn free_dofs(&self) -> usize {
        self.free_count
    }

    /// Links (bonds and contact candidates) of the network.
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// The load steps solved so far.
    pub fn steps(&self) -> &[StepReport] {
        &self.steps
    }

    /// The prescribed displacements: every wall's, then every held degree of freedom's.
    fn prescribed(&self) -> Vec<f64> {
        let walls = self.walls.iter().flat_map(|w| [w.x, w.y]);
        walls.chain(self.held.iter().zip(&self.u).filter(|(h, _)| **h).map(|(_, u)| *u)).collect()
    }

    /// Displacement of particle `k` from the world's position (m).
    pub fn displacement(&self, k: usize) -> DVec2 {
        DVec2::new(self.u[3 * k], self.u[3 * k + 1])
    }

    /// Rotation of particle `k` (rad, counter-clockwise).
    pub fn rotation(&self, k: usize) -> f64 {
        self.u[3 * k + 2]
    }

    /// The generalized deformation `e = B u` of link `l`.
    fn deformation(&self, l: usize) -> [f64; 3] {
        let link = &self.links[l];
        let mut q = [0.0; 6];
        match link.i {
            Body::Particle(i) => q[..3].copy_from_slice(&self.u[3 * i..3 * i + 3]),
            Body::Wall(w) => {
                q[0] = self.walls[w].x;
                q[1] = self.walls[w].y;
            }
        }
        q[3..].copy_from_slice(&self.u[3 * link.j..3 * link.j + 3]);
        let r = &link.rows;
        let dot = |row: &[f64; 6]| row.iter().zip(&q).map(|(a, b)| a * b).sum::<f64>();
        [dot(&r.normal), dot(&r.shear), dot(&r.rotation)]
    }

    /// Springs of link `l` for the contact states now.
    fn springs(&self, l: usize) -> Springs {
        link_springs(&self.links[l], self.contacts[l])
    }

    /// Generalized stresses `[s_n, s_s, s_r]` of link `l` at the current displacements.
    fn stresses(&self, l: usize) -> [f64; 3] {
        let e = self.deformation(l);
        let s = self.springs(l);
        [s.c[0] + s.k[0] * e[0], s.c[1] + s.k[1] * e[1], s.c[2] + s.k[2] * e[2]]
    }

    /// Solves one load step to the total `load` (measured from the world's state). A contact
    /// that changes its state four times within the step (cycling between stick and slip,
    /// or open and closed) keeps its state from then on; [`StepReport::cycling`] counts them.
    pub fn solve(&mut self, load: &Load) -> Result<StepReport> {
        let start = Instant::now();
        let step = self.steps.len() + 1;
        let prescribed_before = self.prescribed();
        let n = self.world.particles().len();
        let nw = self.world.walls().len();
        // Shear state at the start of the step, before the new displacements are prescribed.
        for l in 0..self.links.len() {
            if self.contacts[l].is_some() {
                let e_s = self.deformation(l)[1];
                let t = self.contacts[l].as_mut().expect("a contact");
                t.shear_at_start = t.shear;
                t.shear_deformation_at_start = e_s;
                t.flips = 0;
            }
        }
        if !load.wall_displacement.is_empty() && load.wall_displacement.len() != nw {
            return Err(StaticError::IndexOutOfRange {
                what: "wall displacement list of length",
                index: load.wall_displacement.len(),
                len: nw,
            });
        }
        for (w, d) in load.wall_displacement.iter().enumerate() {
            if !(d.x.is_finite() && d.y.is_finite()) {
                return Err(StaticError::InvalidParameter {
                    field: "wall_displacement",
                    value: if d.x.is_finite() { d.y } else { d.x },
                    allowed: "finite",
                });
            }
            self.walls[w] = *d;
        }
        for pd in &load.particle_displacement {
            let k = pd.particle;
            if k >= n {
                return Err(StaticError::IndexOutOfRange { what: "particle", index: k, len: n });
            }
            let values = [pd.displacement.x, pd.displacement.y, pd.rotation];
            for (c, v) in values.into_iter().enumerate() {
                if !v.is_finite() {
                    return Err(StaticError::InvalidParameter {
                        field: "particle_displacement",
                        value: v,
                        allowed: "finite",
                    });
                }
                if self.held[3 * k + c] {
                    self.u[3 * k + c] = v;
                } else if v != 0.0 {
                    return Err(StaticError::NotHeld { particle: k, dof: ["x", "y", "rotation"][c] });
                }
            }
        }
        let mut external = vec![0.0; 3 * n];
        for pl in &load.point_loads {
            if pl.particle >= n {
                return Err(StaticError::IndexOutOfRange { what: "particle", index: pl.particle, len: n });
            }
            if !(pl.force.is_finite() && pl.moment.is_finite()) {
                return Err(StaticError::InvalidParameter {
                    field: "point_load",
                    value: f64::NAN,
                    allowed: "finite",
                });
            }
            let k = pl.particle;
            external[3 * k] += pl.force.x;
            external[3 * k + 1] += pl.force.y;
            external[3 * k + 2] += pl.moment;
        }
        // Predictor: a gap that the prescribed motion alone closes (to rounding) joins now,
        // so that a platen moved onto the specimen holds it from the first solve on.
        for l in 0..self.links.len() {
            let follows =
                self.options.contacts == ContactMode::ActiveSet || matches!(self.links[l].i, Body::Wall(_));
            if follows {
                let (Some(c), Some(t)) = (self.links[l].contact, self.contacts[l]) else { continue };
                if t.state == ContactState::Open {
                    let gap_closed = c.overlap - self.deformation(l)[0];
                    if gap_closed > -1e-9 * self.world.particles().radius()[self.links[l].j] {
                        let state = if c.friction > 0.0 { ContactState::Stick } else { ContactState::Slip };
                        let e_s = self.deformation(l)[1];
                        self.contacts[l] = Some(ContactTrack {
                            state,
                            flips: 0,
                            normal: c.normal * gap_closed.max(0.0),
                            shear: 0.0,
                            shear_at_start: 0.0,
                            shear_deformation_at_start: e_s,
                        });
                    }
                }
            }
        }
        // State predictor: from the second step on, the free displacements are extrapolated
        // from the last step in proportion to the prescribed displacement increments, and the
        // contact states set from them (not counted as state changes), so that the first
        // solve starts near the step's own states. Should the predicted states leave the
        // system unsolvable, the step starts from its own states instead.
        let increment = self
            .prescribed()
            .iter()
            .zip(&prescribed_before)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt();
        let u_at_start = self.u.clone();
        let mut unpredicted = None;
        if let (ContactMode::ActiveSet, Some((before, last))) = (self.options.contacts, &self.last_step) {
            if *last > 0.0 && increment > 0.0 {
                let ratio = increment / last;
                for (d, free) in self.free.iter().enumerate() {
                    if free.is_some() {
                        self.u[d] = u_at_start[d] + ratio * (u_at_start[d] - before[d]);
                    }
                }
                unpredicted = Some(self.contacts.clone());
                self.update_contacts();
                for t in self.contacts.iter_mut().flatten() {
                    t.flips = 0;
                }
            }
        }
        let (mut iterations, mut factorisations) = (0, 0);
        loop {
            iterations += 1;
            let solved = match (self.solve_linear(&external, step), unpredicted.take()) {
                (Err(_), Some(own)) => {
                    self.contacts = own;
                    self.u.copy_from_slice(&u_at_start);
                    self.solve_linear(&external, step)
                }
                (solved, _) => solved,
            };
            if solved? {
                factorisations += 1;
            }
            let (changing, settled) = self.update_contacts();
            if changing == 0 && settled {
                break;
            }
            if iterations >= self.options.max_iterations {
                return Err(StaticError::ActiveSetNotConverged { step, iterations, changing });
            }
        }
        let mut counts = (0, 0, 0);
        let cycling = self.contacts.iter().flatten().filter(|t| t.flips >= FLIP_LIMIT).count();
        for t in self.contacts.iter().flatten() {
            match t.state {
                ContactState::Open => counts.0 += 1,
                ContactState::Stick => counts.1 += 1,
                ContactState::Slip => counts.2 += 1,
            }
        }
        let report = StepReport {
            step,
            iterations,
            factorisations,
            contacts: counts,
            cycling,
            seconds: start.elapsed().as_secs_f64(),
        };
        self.steps.push(report);
        self.last_step = Some((u_at_start, increment));
        Ok(report)
    }

    /// Solves `K u = f` for the current contact states; writes the free displacements.
    /// Returns whether it factorised the matrix (false: the previous factorisation served).
    fn solve_linear(&mut self, external: &[f64], step: usize) -> Result<bool> {
        let springs: Vec<Springs> = (0..self.links.len()).map(|l| self.springs(l)).collect();
        let mut values = Vec::with_capacity(self.argsort_len());
        let mut rhs = vec![0.0; self.free_count];
        for (d, f) in self.free.iter().zip(external) {
            if let Some(x) = d {
                rhs[*x] += f;
            }
        }
        let mut prescribed = [0.0; 6];
        for (l, (link, dofs)) in self.links.iter().zip(&self.link_dofs).enumerate() {
            let s = springs[l];
            let r = &link.rows;
            let rows = [&r.normal, &r.shear, &r.rotation];
            // Prescribed displacements of this link's degrees of freedom.
            match link.i {
                Body::Particle(i) => prescribed[..3].copy_from_slice(&self.u[3 * i..3 * i + 3]),
                Body::Wall(w) => prescribed[..3].copy_from_slice(&[self.walls[w].x, self.walls[w].y, 0.0]),
            }
            prescribed[3..].copy_from_slice(&self.u[3 * link.j..3 * link.j + 3]);
            for (m, row) in rows.iter().enumerate() {
                let e_known: f64 =
                    (0..6).filter(|&a| dofs[a].is_none()).map(|a| row[a] * prescribed[a]).sum();
                let g = s.c[m] + s.k[m] * e_known;
                for a in 0..6 {
                    if let Some(x) = dofs[a] {
                        rhs[self.free[x].expect("free")] -= row[a] * g;
                    }
                }
            }
            for a in 0..6 {
                for b in a..6 {
                    if dofs[a].is_some() && dofs[b].is_some() {
                        values.push(
                            s.k[0] * rows[0][a] * rows[0][b]
                                + s.k[1] * rows[1][a] * rows[1][b]
                                + s.k[2] * rows[2][a] * rows[2][b],
                        );
                    }
                }
            }
        }
        values.extend(std::iter::repeat_n(0.0, self.free_count));
        let same_matrix = self.factor.as_ref().and_then(|f| f.matrix.as_ref()).is_some_and(|previous| {
            previous.len() == values.len()
                && previous.iter().zip(&values).all(|(a, b)| a.to_bits() == b.to_bits())
        });
        if !same_matrix {
            let rows = self.links.iter().zip(&self.link_dofs).zip(&springs).flat_map(|((link, dofs), s)| {
                let r = &link.rows;
                [(&r.normal, s.k[0]), (&r.shear, s.k[1]), (&r.rotation, s.k[2])]
                    .into_iter()
                    .map(move |(coefficients, stiffness)| RowView { dofs, coefficients, stiffness })
            });
            let p = self.world.particles();
            check_constraints(rows, &self.held, p.pos(), p.radius())?;
            let matrix = SparseColMat::new_from_argsort(self.pattern.clone(), &self.argsort, &values)
                .map_err(|e| StaticError::Solver(format!("{e:?}")))?;
            let factor = match self.factor.take() {
                Some(f) => f,
                None => Factor::new(matrix.symbolic())?,
            };
            let factor = self.factor.insert(factor);
            factor.factorise(matrix.as_ref(), values).map_err(|e| match e {
                Some(index) => StaticError::Singular { pivot: index, dofs: self.free_count, step },
                None => StaticError::Solver("the numeric factorisation failed".into()),
            })?;
        }
        let factor = self.factor.as_mut().expect("factorised above");
        let mut x = Mat::<f64>::from_fn(self.free_count, 1, |i, _| rhs[i]);
        factor.solve_in_place(x.as_mut());
        for (d, f) in self.free.iter().enumerate() {
            if let Some(k) = f {
                let v = x[(*k, 0)];
                if !v.is_finite() {
                    return Err(StaticError::NotFinite { step });
                }
                self.u[d] = v;
            }
        }
        Ok(!same_matrix)
    }

    fn argsort_len(&self) -> usize {
        self.link_dofs.len() * 21 + self.free_count
    }

    /// Updates the contact states from the current displacements (active-set mode); returns
    /// how many states changed and whether the sliding forces have settled.
    fn update_contacts(&mut self) -> (usize, bool) {
        let mode = self.options.contacts;
        let mut changing = 0;
        let mut largest_change: f64 = 0.0;
        let mut largest_normal: f64 = 0.0;
        let trial_normal = |l: usize| {
            let c = self.links[l].contact.expect("a contact");
            c.normal * (c.overlap - self.deformation(l)[0])
        };
        let band = self.options.tolerance
            * (0..self.links.len())
                .filter(|&l| self.links[l].contact.is_some())
                .map(|l| trial_normal(l).abs())
                .fold(0.0, f64::max);
        for l in 0..self.links.len() {
            let Some(c) = self.links[l].contact else { continue };
            let e = self.deformation(l);
            let t = self.contacts[l].expect("a tracked contact");
            let normal = c.normal * (c.overlap - e[0]);
            let stick_shear = t.shear_at_start - c.shear * (e[1] - t.shear_deformation_at_start);
            // The platens' contacts are boundary conditions: they follow the load in both modes.
            let follows = mode == ContactMode::ActiveSet || matches!(self.links[l].i, Body::Wall(_));
            let (next, sliding_change) = t.next(normal, stick_shear, c.friction, band, follows);
            if next.state != t.state {
                changing += 1;
            }
            if let Some(change) = sliding_change {
                largest_change = largest_change.max(change);
            }
            largest_normal = largest_normal.max(next.normal.abs());
            self.contacts[l] = Some(next);
        }
        (changing, largest_change <= self.options.tolerance * largest_normal)
    }

    /// Force the particles exert on each wall (N), as [`dem_core::Wall::force`].
    pub fn wall_forces(&self) -> Vec<DVec2> {
        let mut out = vec![DVec2::ZERO; self.world.walls().len()];
        for (l, link) in self.links.iter().enumerate() {
            if let Body::Wall(w) = link.i {
                let s = self.stresses(l);
                let r = &link.rows;
                let grad = DVec2::new(
                    r.normal[0] * s[0] + r.shear[0] * s[1] + r.rotation[0] * s[2],
                    r.normal[1] * s[0] + r.shear[1] * s[1] + r.rotation[1] * s[2],
                );
                out[w] -= grad;
            }
        }
        out
    }

    /// Net force and moment on particle `k` from its bonds and contacts (N, N m): at
    /// equilibrium minus the point load on a free particle, minus the support force on a
    /// held one.
    pub fn internal_force(&self, k: usize) -> (DVec2, f64) {
        let (mut f, mut m) = (DVec2::ZERO, 0.0);
        for (l, link) in self.links.iter().enumerate() {
            let side = if link.j == k {
                3
            } else if link.i == Body::Particle(k) {
                0
            } else {
                continue;
            };
            let s = self.stresses(l);
            let r = &link.rows;
            let rows = [&r.normal, &r.shear, &r.rotation];
            let g = |a: usize| rows.iter().zip(&s).map(|(row, sm)| row[a] * sm).sum::<f64>();
            // The force on the particle is minus the gradient of the strain energy.
            f -= DVec2::new(g(side), g(side + 1));
            m -= g(side + 2);
        }
        (f, m)
    }

    /// Forces of the intact bonds.
    pub fn bond_forces(&self) -> Vec<BondForce> {
        self.links
            .iter()
            .enumerate()
            .filter_map(|(l, link)| {
                let b = link.bond?;
                let e = self.deformation(l);
                let s = [
                    b.initial[0] + b.normal * e[0],
                    b.initial[1] + b.shear * e[1],
                    b.initial[2] + b.bending * e[2],
                ];
                Some(BondForce { bond: b.index, normal: s[0], shear: -s[1], moment: -s[2] })
            })
            .collect()
    }

    /// Forces of the contact candidates (open ones with zero force).
    pub fn contact_forces(&self) -> Vec<ContactForce> {
        self.links
            .iter()
            .zip(&self.contacts)
            .filter_map(|(link, t)| {
                let t = (*t)?;
                let (i, wall) = match link.i {
                    Body::Particle(i) => (Some(i), None),
                    Body::Wall(w) => (None, Some(w)),
                };
                Some(ContactForce { i, wall, j: link.j, normal: t.normal, shear: t.shear, state: t.state })
            })
            .collect()
    }

    /// Strain energy of the bonds and contacts (J), as [`dem_core::Energies`] counts it:
    /// `Fn^2/(2 kn A) + Fs^2/(2 ks A) + Mb^2/(2 kn I)` per bond, `Fn^2/(2 kn) + Fs^2/(2 ks)`
    /// per contact in touch.
    pub fn strain_energy(&self) -> f64 {
        let mut total = 0.0;
        for (l, link) in self.links.iter().enumerate() {
            if let Some(b) = link.bond {
                let e = self.deformation(l);
                let s = [
                    b.initial[0] + b.normal * e[0],
                    b.initial[1] + b.shear * e[1],
                    b.initial[2] + b.bending * e[2],
                ];
                total += 0.5 * (s[0] * s[0] / b.normal + s[1] * s[1] / b.shear + s[2] * s[2] / b.bending);
            }
        }
        for (link, t) in self.links.iter().zip(&self.contacts) {
            if let (Some(c), Some(t)) = (link.contact, t) {
                if t.state != ContactState::Open {
                    total += 0.5 * (t.normal * t.normal / c.normal + t.shear * t.shear / c.shear);
                }
            }
        }
        total
    }

    /// The tangent stiffness of the current contact states over every degree of freedom of
    /// every particle (`3 k + c`, held or not; walls excluded), both triangles, as
    /// `(row, column, value)` with duplicates summed. For tests and inspection.
    pub fn tangent_matrix(&self) -> Vec<(usize, usize, f64)> {
        let mut entries = std::collections::BTreeMap::new();
        for (l, link) in self.links.iter().enumerate() {
            let s = self.springs(l);
            let r = &link.rows;
            let rows = [&r.normal, &r.shear, &r.rotation];
            let mut dofs = [None; 6];
            if let Body::Particle(i) = link.i {
                for c in 0..3 {
                    dofs[c] = Some(3 * i + c);
                }
            }
            for c in 0..3 {
                dofs[3 + c] = Some(3 * link.j + c);
            }
            for a in 0..6 {
                for b in 0..6 {
                    if let (Some(x), Some(y)) = (dofs[a], dofs[b]) {
                        let v: f64 = (0..3).map(|m| s.k[m] * rows[m][a] * rows[m][b]).sum();
                        *entries.entry((x, y)).or_insert(0.0) += v;
                    }
                }
            }
        }
        entries.into_iter().map(|((a, b), v)| (a, b, v)).collect()
    }
}

impl std::fmt::Debug for StaticRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StaticRun")
            .field("particles", &self.world.particles().len())
            .field("links", &self.links.len())
            .field("free_dofs", &self.free_count)
            .field("options", &self.options)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

/// Springs of `link` for the contact state `track`.
/// faer's supernodal Cholesky factorisation with storage kept between factorisations: the
/// symbolic analysis (once), the factor's values and the scratch of the factorisation and of
/// the solves. [`faer::sparse::linalg::solvers::Llt`] computes the same, but allocates and
/// clears its storage anew for each factorisation and solve (about a third of the time of
/// a 67k-disk active set went to that).
struct Factor {
    symbolic: SymbolicCholesky<usize>,
    /// The factor's values (valid when `matrix` is `Some`).
    values: Vec<f64>,
    /// The matrix values the factor was made from.
    matrix: Option<Vec<f64>>,
    factor_scratch: MemBuffer,
    solve_scratch: MemBuffer,
}

impl Factor {
    /// The symbolic analysis of `pattern` (upper triangle) and the storage for its factor.
    fn new(pattern: faer::sparse::SymbolicSparseColMatRef<'_, usize>) -> Result<Factor> {
        let solver = |e: faer::sparse::FaerError| StaticError::Solver(format!("{e:?}"));
        let symbolic =
            factorize_symbolic_cholesky(pattern, Side::Upper, Default::default(), Default::default())
                .map_err(solver)?;
        let par = faer::get_global_parallelism();
        let factor_scratch =
            MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
                .map_err(|e| StaticError::Solver(format!("{e:?}")))?;
        let solve_scratch = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(1, par))
            .map_err(|e| StaticError::Solver(format!("{e:?}")))?;
        let values = vec![0.0; symbolic.len_val()];
        Ok(Factor { symbolic, values, matrix: None, factor_scratch, solve_scratch })
    }

    /// Factorises `matrix` (upper triangle), whose values are `values`. On failure the
    /// factor is invalid and the error is the pivot that was not positive, if that was it.
    fn factorise(
        &mut self,
        matrix: faer::sparse::SparseColMatRef<'_, usize, f64>,
        values: Vec<f64>,
    ) -> std::result::Result<(), Option<usize>> {
        self.matrix = None;
        let par = faer::get_global_parallelism();
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.values,
                matrix,
                Side::Upper,
                Default::default(),
                par,
                MemStack::new(&mut self.factor_scratch),
                Default::default(),
            )
            .map_err(|e| match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => Some(index),
                #[allow(unreachable_patterns)]
                _ => None,
            })?;
        self.matrix = Some(values);
        Ok(())
    }

    /// Solves with the factor in place (the factor must be valid).
    fn solve_in_place(&mut self, rhs: faer::MatMut<'_, f64>) {
        let par = faer::get_global_parallelism();
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            faer::Conj::No,
            rhs,
            par,
            MemStack::new(&mut self.solve_scratch),
        );
    }
}

fn link_springs(link: &Link, track: Option<ContactTrack>) -> Springs {
    let mut s = Springs::default();
    if let Some(b) = link.bond {
        s.k = [b.normal, b.shear, b.bending];
        s.c = b.initial;
    }
    if let (Some(c), Some(t)) = (link.contact, track) {
        if t.state != ContactState::Open {
            // Normal: Fn = kn (overlap0 - e_n), generalized stress -Fn.
            s.k[0] += c.normal;
            s.c[0] -= c.normal * c.overlap;
            match t.state {
                // Shear: Fs = Fs_start - ks (e_s - e_s_start), generalized stress -Fs.
                ContactState::Stick => {
                    s.k[1] += c.shear;
                    s.c[1] += -t.shear_at_start - c.shear * t.shear_deformation_at_start;
                }
                ContactState::Slip => s.c[1] -= t.shear,
                ContactState::Open => {}
            }
        }
    }
    s
}

/// Local-to-global degrees of freedom of `link` (`3 k + c`, `None` where held or a wall).
fn dofs_of(link: &Link, held: &[bool]) -> [Option<usize>; 6] {
    let mut d = [None; 6];
    if let Body::Particle(i) = link.i {
        for c in 0..3 {
            d[c] = (!held[3 * i + c]).then_some(3 * i + c);
        }
    }
    for c in 0..3 {
        d[3 + c] = (!held[3 * link.j + c]).then_some(3 * link.j + c);
    }
    d
}

fn mark(held: &mut [bool], k: usize, f: Fixity) {
    if f.contains(Fixity::X) {
        held[3 * k] = true;
    }
    if f.contains(Fixity::Y) {
        held[3 * k + 1] = true;
    }
    if f.contains(Fixity::ROTATION) {
        held[3 * k + 2] = true;
    }
}

/// State changes of one contact in one load step after which it keeps its state.
const FLIP_LIMIT: u32 = 4;

/// Ramps `load` linearly over `steps` load steps from the world's state and returns the run.
pub fn solve_ramped<'w>(
    world: &'w World,
    load: &Load,
    steps: usize,
    options: StaticOptions,
    held: &[(usize, Fixity)],
) -> Result<StaticRun<'w>> {
    if steps == 0 {
        return Err(StaticError::InvalidParameter { field: "load_steps", value: 0.0, allowed: ">= 1" });
    }
    let mut run = StaticRun::new(world, options, held)?;
    for s in 1..=steps {
        run.solve(&load.scaled(s as f64 / steps as f64))?;
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::{ContactState, ContactTrack, FLIP_LIMIT};

    fn sliding(shear: f64) -> ContactTrack {
        ContactTrack {
            state: ContactState::Slip,
            flips: 0,
            normal: 1.0,
            shear,
            shear_at_start: 0.0,
            shear_deformation_at_start: 0.0,
        }
    }

    #[test]
    fn a_sliding_contact_that_keeps_reversing_keeps_its_direction_after_the_flip_limit() {
        // Friction 0.5 on a normal force of 1 N: the sliding force is 0.5 N. The trial shear
        // (1 N) points the other way at every iteration, so each iteration reverses it.
        let (mu, normal) = (0.5, 1.0);
        let mut t = sliding(mu * normal);
        for k in 1..=FLIP_LIMIT {
            let trial = if k % 2 == 1 { -1.0 } else { 1.0 };
            let (next, change) = t.next(normal, trial, mu, 0.0, true);
            assert_eq!(next.state, ContactState::Slip);
            assert_eq!(next.shear, (mu * normal).copysign(trial), "iteration {k}");
            assert_eq!(change, Some(2.0 * mu * normal), "iteration {k}");
            assert_eq!(next.flips, k, "a reversal counts as a flip");
            t = next;
        }
        // At the limit the direction stays, whichever way the trial shear points.
        let kept = t.shear;
        for trial in [-1.0, 1.0, -1.0] {
            let (next, change) = t.next(normal, trial, mu, 0.0, true);
            assert_eq!((next.state, next.shear), (ContactState::Slip, kept));
            assert_eq!(change, Some(0.0), "a settled sliding force");
            t = next;
        }
        assert_eq!(t.flips, FLIP_LIMIT);
    }

    #[test]
    fn a_contact_cycling_between_states_is_kept_in_its_state_after_the_flip_limit() {
        // A trial shear just below and just above the friction limit, by turns: stick, slip,
        // stick, ... until the limit, then it stays where it is.
        let (mu, normal) = (0.5, 1.0);
        let mut t = ContactTrack { state: ContactState::Stick, ..sliding(0.0) };
        for k in 1..=FLIP_LIMIT + 3 {
            let trial = if t.state == ContactState::Stick { 0.6 } else { 0.4 };
            let (next, _) = t.next(normal, trial, mu, 0.0, true);
            if k <= FLIP_LIMIT {
                assert_ne!(next.state, t.state, "iteration {k} changes the state");
                assert_eq!(next.flips, k);
            } else {
                assert_eq!(next.state, t.state, "iteration {k} keeps the state");
                assert_eq!(next.flips, FLIP_LIMIT);
            }
            t = next;
        }
        // A contact not allowed to follow (dynamic-tangent mode, between particles) never moves.
        let (next, _) =
            ContactTrack { state: ContactState::Stick, ..sliding(0.0) }.next(-1.0, 9.0, mu, 0.0, false);
        assert_eq!((next.state, next.flips), (ContactState::Stick, 0));
    }

    #[test]
    fn opening_and_closing_need_the_margin() {
        let t = ContactTrack { state: ContactState::Open, normal: 0.0, ..sliding(0.0) };
        // A closed contact opens only past -band; an open one closes only past +band.
        assert_eq!(t.next(0.05, 0.0, 0.5, 0.1, true).0.state, ContactState::Open);
        assert_eq!(t.next(0.2, 0.0, 0.5, 0.1, true).0.state, ContactState::Stick);
        let closed = ContactTrack { state: ContactState::Stick, ..t };
        assert_eq!(closed.next(-0.05, 0.0, 0.5, 0.1, true).0.state, ContactState::Stick);
        let (opened, _) = closed.next(-0.2, 0.0, 0.5, 0.1, true);
        assert_eq!((opened.state, opened.normal, opened.shear), (ContactState::Open, 0.0, 0.0));
    }
}

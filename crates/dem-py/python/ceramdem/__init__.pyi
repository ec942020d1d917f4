"""Type stubs of ceramdem: bonded-particle DEM of brittle SiC ceramics.

All quantities are SI: lengths m, stresses Pa, time s, forces N (per metre of out-of-plane
thickness at the default t = 1 m), angles rad. Arrays are numpy float64 (vectors of shape
(n, 2)) or int64; they are copies. Bad input raises ValueError with the Rust error's message
(field, value, allowed range); faults while simulating raise SimulationError.
"""

from os import PathLike
from typing import Any, Callable, Dict, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, PathLike[str]]
_F64 = npt.NDArray[np.float64]
_I64 = npt.NDArray[np.int64]

__version__: str

class SimulationError(RuntimeError):
    """A fault while simulating: a runaway or non-finite particle, a placement or genesis stage that could not reach its goal. The message names the step, particle or stage."""

class ContactParams:
    """Linear contact law (paper eq 4): effective modulus `emod` (Pa), normal-to-shear stiffness
    ratio `kratio` (-), friction coefficient `friction` (-), dashpot damping ratios
    `damp_normal` (-) and `damp_shear` (-, 0 = off). Immutable: make a changed copy with
    `replace(**fields)`.
    """
    def __init__(self, emod: float = 211e9, kratio: float = 1.21, friction: float = 0.7,
                 damp_normal: float = 0.0, damp_shear: float = 0.0) -> None: ...
    emod: float  # effective modulus E* (Pa), read-only
    """Effective modulus `E*` (Pa)."""
    kratio: float  # normal-to-shear stiffness ratio (-)
    """Normal-to-shear stiffness ratio `kappa*` (-)."""
    friction: float  # Coulomb friction coefficient (-)
    """Coulomb friction coefficient (-)."""
    damp_normal: float  # normal dashpot critical damping ratio (-)
    """Normal critical damping ratio of the dashpot (-)."""
    damp_shear: float  # shear dashpot critical damping ratio (-)
    """Shear critical damping ratio of the dashpot (-)."""
    def replace(self, **fields: float) -> ContactParams:
        """A copy with the given fields changed, validated."""
        ...

class BondParams:
    """Linear parallel bond (paper eqs 5-8): modulus `emod` (Pa), stiffness ratio `kratio` (-),
    tensile strength `tensile_strength` (Pa), cohesion `cohesion` (Pa), friction angle
    `friction_angle` (rad), radius multiplier `radius_multiplier` (-, the bond radius over
    the smaller disk's) and moment factor `moment_factor` (-, PFC's pb_mcf: the share of the
    bending moment in the peak normal stress). Immutable: make a changed copy with
    `replace(**fields)`.
    """
    def __init__(self, emod: float = 211e9, kratio: float = 1.21, tensile_strength: float = 7.8e8,
                 cohesion: float = 5e9, friction_angle: float = 0.0, radius_multiplier: float = 1.0,
                 moment_factor: float = 1.0) -> None: ...
    emod: float  # bond modulus (Pa)
    """Bond effective modulus (Pa)."""
    kratio: float  # bond stiffness ratio (-)
    """Bond normal-to-shear stiffness ratio (-)."""
    tensile_strength: float  # sigma_c (Pa)
    """Tensile strength `sigma_c` (Pa)."""
    cohesion: float  # c (Pa)
    """Cohesion `c` of the shear strength (Pa)."""
    friction_angle: float  # phi (rad)
    """Friction angle `phi` of the shear strength (rad)."""
    radius_multiplier: float  # lambda (-)
    """Radius multiplier `lambda` (-)."""
    moment_factor: float  # beta (-)
    """Moment-contribution factor `beta` (-)."""
    def replace(self, **fields: float) -> BondParams:
        """A copy with the given fields changed, validated."""
        ...

class Material:
    """A bonded-particle material: grain `density` (kg/m^3), `contact` and `bond` parameters and
    the bond installation gap `bond_gap` (m, at resolution 1). A calibrated set also has a
    `genesis` material: specimens are packed and bonded with it and then given this one
    (keeping their strains), as the calibration measured them; `pack()` does that.

    Every setter validates and raises `ValueError` naming the field.
    """
    def __init__(self, density: float = 2600.0, contact: Optional[ContactParams] = None,
                 bond: Optional[BondParams] = None, bond_gap: float = 2e-7,
                 genesis: Optional[Material] = None) -> None: ...
    density: float
    """Grain density (kg/m^3)."""
    bond_gap: float
    """Largest surface gap at which a bond is installed (m, at resolution 1: a specimen
    packed at resolution F bonds within F times this gap).
    """
    contact: ContactParams
    """Contact law parameters (an immutable `ContactParams`; assign a new one to change)."""
    bond: BondParams
    """Parallel bond parameters (an immutable `BondParams`; assign a new one to change)."""
    genesis: Optional[Material]
    """The material specimens are packed and bonded with before they are given this one
    (a copy), or `None`: packed with this material.
    """
    name: Optional[str]
    """Name of a material set (`None` for a plain material)."""
    note: Optional[str]
    """Note of a material set: how it was obtained (`None` for a plain material)."""
    @staticmethod
    def table2() -> Material:
        """The paper's Table 2 micro-parameters for SiC."""
        ...
    @staticmethod
    def calibrated() -> Material:
        """The project's calibrated set, `calibrated-f2` under its old name `calibrated`
        (`studies/materials/calibrated-f2.json`), with its genesis
        material (Table 2).
        """
        ...
    @staticmethod
    def calibrated_f2() -> Material:
        """The set calibrated at resolution 2 (`calibrated-f2.json`)."""
        ...
    @staticmethod
    def calibrated_f4() -> Material:
        """The set calibrated at resolution 4 (`calibrated-f4.json`)."""
        ...
    @staticmethod
    def calibrated_shear() -> Material:
        """The set calibrated with the shear targets (`calibrated-shear.json`)."""
        ...
    @staticmethod
    def shipped(name: str) -> Material:
        """A shipped set by name: `table2`, `calibrated-f2`, `calibrated-f4`, `calibrated-shear`,
        or `calibrated`, the old name of `calibrated-f2`.
        """
        ...
    @staticmethod
    def shipped_names() -> list[str]:
        """The names `shipped()` accepts."""
        ...
    @staticmethod
    def from_json(text: str) -> Material:
        """Reads a `Material` JSON object or a material set (`name`, `note`, `material`,
        `genesis`), validating every material; raises `ValueError`.
        """
        ...
    def to_json(self) -> str:
        """JSON text: a `Material` object, or a material set if this material has a genesis
        material or a name (the form `from_json` and `cargo xtask lab --material` read).
        """
        ...
    def validate(self) -> None:
        """Raises `ValueError` if a field is out of range (setters already check)."""
        ...
    def replace(self, **fields: object) -> Material:
        """A copy with the given fields (`density`, `contact`, `bond`, `bond_gap`, `genesis`)
        changed.
        """
        ...

class Pore:
    """An elliptical pore: centre `x` (m), `y` (m), semi-major axis `a` (m), semi-minor axis
    `b` (m), inclination `theta` (rad) of the major axis from +x.
    """
    def __init__(self, x: float, y: float, a: float, b: float, theta: float) -> None: ...
    centre: Tuple[float, float]
    """Centre `(x, y)` (m)."""
    a: float
    """Semi-major axis (m)."""
    b: float
    """Semi-minor axis (m)."""
    theta: float
    """Inclination of the major axis from +x (rad)."""
    aspect_ratio: float
    """Aspect ratio `b / a`."""
    area: float
    """Area `pi a b` (m^2)."""
    def contains(self, x: float, y: float) -> bool:
        """True if the point `x` (m), `y` (m) lies inside the pore."""
        ...

class CarveReport:
    """What carving did: `content` p (eq 9) and `eccentricity` q (eq 13) of the pores over the
    specimen area, `density` 3p + q, the union area of overlapping pores, the particles and
    bonds removed and the solid area actually removed.
    """
    pore_count: int
    """Pores carved."""
    specimen_area: float
    """Specimen area A (m^2)."""
    content: float
    """Nominal pore content p = sum(pi a b) / A (-)."""
    eccentricity: float
    """Eccentricity q = sum(pi (a - b)^2) / A (-)."""
    density: float
    """Pore density 3p + q (-)."""
    overlapping_pairs: int
    """Pairs of overlapping pores."""
    pore_union_area: float
    """Area covered by the pores (overlaps once) (m^2)."""
    union_content: float
    """Union area over A (-)."""
    removed_particles: int
    """Particles deleted."""
    remaining_particles: int
    """Particles left."""
    removed_bonds: int
    """Bonds deleted with them."""
    removed_solid_area: float
    """Solid (disk) area deleted (m^2)."""
    removed_solid_fraction: float
    """Solid area deleted over the solid area before (-)."""
    def to_dict(self) -> dict:
        """The report as a dict."""
        ...

class Specimen:
    """A packed, bonded specimen: its world, the specimen rectangle, the genesis report and the
    pores carved so far. Lengths in m, stresses in Pa.
    """
    world: World  # a shared read-only view
    """The specimen's world, to read (positions, bonds, contact forces, ...): the same
    object on every access until the specimen changes (`carve`), so reading it in a loop
    copies nothing. It is a snapshot: stepping or editing it does not change the
    specimen. Call `world.copy()` for a world of your own to step; editing the view itself
    still works (it then stops being the view, and the next access makes a new one) but is
    deprecated and warns.
    """
    particles: int
    """Number of particles."""
    bonds: int
    """Number of intact bonds."""
    width: float
    """Specimen width (m)."""
    height: float
    """Specimen height (m)."""
    area: float
    """Specimen area (m^2), the `A` of the pore content."""
    bounds: Tuple[float, float, float, float]
    """The specimen rectangle `(xmin, ymin, xmax, ymax)` (m)."""
    coarsening: float
    """The coarsening the specimen was packed at (-, the factor its radii were multiplied
    by; 1 = the paper's disks, larger is coarser).
    """
    resolution: float  # deprecated: coarsening
    """The old name of `coarsening` (-; deprecated, it warns)."""
    seed: int
    """Seed of the genesis."""
    mean_radius: float
    """Mean particle radius (m)."""
    report: dict
    """The genesis report as a dict (particles, bonds, porosity, coordination, stages, ...)."""
    pores: list[Pore]
    """The pores carved so far."""
    material: Material
    """The specimen's material (micro-parameters; the bond gap as held by the world, i.e.
    scaled by the resolution).
    """
    @staticmethod
    def from_arrays(positions: npt.ArrayLike, radii: npt.ArrayLike, *, material: Optional[Material] = None,
                    coarsening: float = 1.0, bounds: Optional[Tuple[float, float, float, float]] = None,
                    bonds: Optional[npt.ArrayLike] = None) -> Specimen:
        """A specimen from one's own disks: `positions` (n, 2) and `radii` (n,) (m), bonded by
        the material's gap (every pair whose surfaces are at most `material.bond_gap` x
        `coarsening` apart, overlapping pairs included) or, with `bonds`, exactly the pairs of
        that (m, 2) integer array. The specimen rectangle is `bounds` (m), `(x_min, y_min,
        x_max, y_max)`, by default the disks' extent; `coarsening` (-) is the factor the radii
        were multiplied by (1 for the paper's 4.5-6.75 um disks; it scales the material's bond
        gap as `pack()` does). `material=None` is Table 2. The specimen is not relaxed: give
        positions in equilibrium (or step a `World` first and use `Specimen.from_world`).
        Raises `ValueError` naming a field out of range.
        """
        ...
    @staticmethod
    def from_world(world: World, *, coarsening: float = 1.0,
                   bounds: Optional[Tuple[float, float, float, float]] = None) -> Specimen:
        """A specimen from a `World` built and relaxed in Python (a copy of it: particles,
        bonds, material, state). The world must have no walls (remove them by building the
        world without, or copy the particles into `from_arrays`). `bounds` (m) and
        `coarsening` (-) as in `from_arrays` (the world's bond gap stays as it is: it is
        already at the world's scale). Raises `ValueError` naming what does not fit.
        """
        ...
    @staticmethod
    def load(path: _Path) -> Specimen:
        """Loads a specimen saved by `save()` (or `cargo xtask pack --out`). Raises
        `FileNotFoundError`, or `OSError` for a damaged file. Pore outlines are not stored in
        the file: a loaded specimen has `pores == []` (its carved particles stay removed).
        """
        ...
    def save(self, path: _Path) -> None:
        """Writes the specimen atomically as a sealed assembly file (JSON; every float exact)."""
        ...
    def carve(self, pores: Sequence[Pore]) -> CarveReport:
        """Deletes the particles whose centres lie in one of `pores` (and their bonds); returns
        the carve report (content `p`, eccentricity `q`, ...) over the specimen area.
        """
        ...
    def copy(self) -> Specimen:
        """A copy of the specimen."""
        ...

def pack(width: float = 2e-3, height: float = 4e-3, coarsening: Optional[float] = None, seed: int = 1,
         material: Optional[Material] = None, *, porosity: float = 0.16,
         isotropic_stress: float = 20e6, r_min: float = 4.5e-6,
         radius_ratio: float = 1.5, resolution: Optional[float] = None) -> Specimen:
    """Packs a bonded specimen `width` (m) x `height` (m) from `seed`, with PFC's bonded-material
    genesis, at `coarsening` (-, the factor every radius is multiplied by: 1 = the paper's
    4.5-6.75 um disks, 2 = disks twice as large, so about 4 times fewer of them; larger is
    coarser). The disks are drawn between `r_min` (m) and `radius_ratio` (-) times it and
    then multiplied by `coarsening`; the material's `bond_gap` (m, given at coarsening 1) is
    multiplied by it too, so a coarser specimen has the same bond network per particle.
    `porosity` (-) is the target 2D porosity and `isotropic_stress` (Pa) the stress installed
    before bonding. With a material set that has a `genesis` material, the specimen is
    packed and bonded with that and then given `material` (as `cargo xtask lab --material`
    does); `material=None` is Table 2. `resolution` (-) is the old name of `coarsening`
    (deprecated; it warns). The GIL is released while packing. Raises `ValueError` for a
    request out of range (naming the field).
    """
    ...
def place_pores(specimen: Specimen, count: int, aspect_ratio: float, *, b2: Optional[float] = None,
                semi_minor: Optional[float] = None, content: Optional[float] = None, seed: int = 1,
                overlap: str = "allow", min_gap: float = 0.0, boundary: str = "centre_inside",
                max_tries: int = 10000,
                region: Optional[Tuple[float, float, float, float]] = None) -> list[Pore]:
    """Places `count` equal pores of aspect ratio `aspect_ratio` (-, b/a in (0, 1]) at random in the
    specimen (or in `region` (m), `(xmin, ymin, xmax, ymax)`), reproducibly from `seed`. Give the
    size by exactly one of: `b2`, the semi-minor axis (m) of the paper's Table 4 at Ar = 0.5
    (the pore keeps that area: b = b2 sqrt(Ar / 0.5)); `semi_minor`, b itself (m); or
    `content` (-), the target pore content p of the specimen area.

    Policies: `overlap="allow"` (pores may overlap) or `"reject"` (a candidate closer than
    `min_gap` (m) to a placed pore is redrawn); `boundary="centre_inside"` (pores may cut the
    edge; the paper's literal reading) or `"fully_inside"`; `max_tries` candidates per pore.
    Returns the pores (carve them with `Specimen.carve`). Raises `ValueError` for bad input and
    `SimulationError` if a pore finds no admissible place.
    """
    ...
def equal_content_b(b_ref: float, ar_ref: float, ar_target: float) -> float:
    """Semi-minor axis (m) at aspect ratio `ar_target` (-) of a pore with the area of one of
    semi-minor axis `b_ref` (m) at aspect ratio `ar_ref` (-) (eq 10 generalised):
    `b_ref sqrt(ar_target / ar_ref)`.
    """
    ...
def table4() -> list[Tuple[int, int, float]]:
    """The paper's Table 4: a list of `(N, b2_um, p2)` for N = 10..50 pores of Ar = 0.5 with
    semi-minor axis b2 = 20..50 um in the 8 mm^2 specimen.
    """
    ...

class UcsSample:
    """One sample of a UCS run, as passed to a `progress` callback (SI units, compression
    positive).
    """
    step: int
    """Step counter."""
    time: float
    """Simulated time (s)."""
    axial_strain: float
    """Axial strain from the platen gap (-)."""
    axial_stress: float
    """Mean platen stress (Pa)."""
    lateral_strain: float
    """Lateral strain (-, expansion positive)."""
    cracks: int
    """Bonds broken so far."""

class UcsResult:
    """The result of a UCS test. Properties in SI units (Pa, -), compression positive; curves as
    numpy arrays, one entry per sample; microcracks as arrays, one entry per broken bond.
    """
    youngs_modulus: Optional[float]
    """Young's modulus E (Pa) fitted in the modulus window; None with fewer than 3 samples."""
    poisson_ratio: Optional[float]
    """Poisson's ratio nu (-) from the same window."""
    youngs_modulus_gauge: Optional[float]
    """E (Pa) with the gauge-band axial strain (free of platen bedding)."""
    poisson_ratio_gauge: Optional[float]
    """nu (-) with the gauge-band axial strain."""
    ucs: float
    """Compressive strength: the peak axial stress (Pa)."""
    strain_at_peak: float
    """Axial strain at the peak (-)."""
    crack_initiation_stress: Optional[float]
    """Crack-initiation stress (Pa): stress when the crack count first reached 1 % of its
    value at the peak; None if no bond broke before the peak.
    """
    first_break_stress: Optional[float]
    """Stress at the first bond break (Pa)."""
    stop: str
    """Why the run stopped: 'PostPeak', 'StrainCap', 'Strain' or 'StepCap'."""
    steps: int
    """Steps of the recorded history."""
    seconds: float
    """Wall-clock seconds of stepping."""
    particles: int
    """Particles and intact bonds at the start."""
    bonds: int
    """Intact bonds at the start."""
    failure_mode: Optional[str]
    """Failure mode (docs/modes.md): 'brittle fracture', 'tensile-shear mix', 'axial
    splitting' or 'undetermined'; None without cracks.
    """
    failure_letter: Optional[str]
    """The paper's region letter of the failure mode (A, B, C or '-')."""
    axial_fraction: Optional[float]
    """Axial share of the directed macrocrack length (-), the measure the mode is read from."""
    step: _I64
    """Step of each sample (int64)."""
    time: _F64
    """Simulated time of each sample (s)."""
    strain: _F64
    """Axial strain (-, platen gap)."""
    stress: _F64
    """Axial stress (Pa, mean of the platens)."""
    lateral_strain: _F64
    """Lateral strain (-, expansion positive)."""
    gauge_strain: _F64
    """Axial strain of the inner gauge bands (-)."""
    cracks_tensile: _I64
    """Bonds broken in tension so far, per sample (int64)."""
    cracks_shear: _I64
    """Bonds broken in shear so far, per sample (int64)."""
    crack_count: _I64
    """Total bonds broken so far, per sample (int64): the crack-count curve."""
    crack_positions: _F64
    """Microcrack midpoints (c, 2) (m)."""
    crack_angles: _F64
    """Microcrack orientations (c,) (rad, crack line from +x, in (-pi/2, pi/2])."""
    crack_lengths: _F64
    """Microcrack lengths (c,) (m, the bond diameter 2 Rbar)."""
    crack_modes: npt.NDArray[np.str_]
    """Microcrack failure modes (c,) as str: 'tensile' or 'shear'."""
    crack_steps: _I64
    """Step at which each microcrack formed (c,) (int64)."""
    def to_json(self) -> str:
        """The full result as JSON text (the Rust `UcsResult`: settings, samples, cracks,
        properties).
        """
        ...
    @staticmethod
    def from_json(text: str, specimen: Optional[Specimen] = None) -> UcsResult:
        """A result from the text of `to_json()` (every float exact). The failure mode needs
        the specimen's geometry and pores, which the text does not hold: pass the `specimen`
        the test ran on to have `failure_mode` again, otherwise it is `None`. Raises
        `ValueError` for text that is not a `UcsResult`.
        """
        ...
    def properties(self) -> dict:
        """The derived properties as a dict (SI units)."""
        ...

_UcsProgress = Optional[Callable[[UcsSample], object]]

class UcsTest:
    """A uniaxial compression test in progress, between two rigid frictionless (by default)
    platens closing at `platen_speed` each (m/s). It can be run in parts (`run(max_steps)`),
    interrupted (Ctrl-C or an exception from `progress`) and continued: the state stays
    consistent after every step.

    Options (SI units): `platen_speed` (m/s, each platen), `elastic_factor` (-, the speed
    multiplier until the first bond break; default the validated 8, or 4 for a specimen with
    pores; 1 = constant speed), `ramp_steps` (steps of the start-up ramp), `sample_every`
    (steps between samples), `platen_friction` (-, the platens' friction coefficient),
    `post_peak_fraction` (-, stop below this fraction of the peak; paper 0.8), `strain_cap`
    (-, stop at this axial strain at the latest), `stop_strain` (-, stop at this strain
    instead: elastic runs), `modulus_window` (-, `("peak_fraction", lo, hi)` with lo, hi as
    fractions of the peak, default (0.1, 0.5), or `("strain", lo, hi)` with axial strains
    (-): where E and nu are fitted), `damage_allowance` (-, the share of bonds that may break
    before the fit window ends), `max_steps` (steps at most), `local_damping` (-, PFC's local
    damping alpha in [0, 1)). Raises `ValueError` naming a bad option.
    """
    def __init__(self, specimen: Specimen, *, platen_speed: float = 0.25,
                 elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                 sample_every: int = 100, platen_friction: float = 0.0,
                 post_peak_fraction: float = 0.8, strain_cap: float = 0.02,
                 stop_strain: Optional[float] = None,
                 modulus_window: Optional[Tuple[str, float, float]] = None,
                 damage_allowance: float = 0.0, max_steps: int = 5_000_000,
                 local_damping: float = 0.7) -> None: ...
    def run(self, max_steps: Optional[int] = None, progress: _UcsProgress = None) -> bool:
        """Steps until the test ends (or `max_steps` more steps), calling `progress(UcsSample)`
        after samples. The GIL is released while stepping; Ctrl-C raises `KeyboardInterrupt`
        after a whole step (call `run()` again to continue). Returns True once done.
        """
        ...
    steps: int
    """Steps taken (of the recorded history)."""
    done: bool
    """True once the test has ended."""
    samples: int
    """Samples recorded so far."""
    world: World
    """A copy of the world in its current state (specimen and platens)."""
    def result(self) -> UcsResult:
        """The result so far (final once `done`)."""
        ...

def ucs(specimen: Specimen, *, platen_speed: float = 0.25, elastic_factor: Optional[float] = None,
        ramp_steps: int = 1000, sample_every: int = 100, platen_friction: float = 0.0,
        post_peak_fraction: float = 0.8, strain_cap: float = 0.02,
        stop_strain: Optional[float] = None,
        modulus_window: Optional[Tuple[str, float, float]] = None,
        damage_allowance: float = 0.0, max_steps: int = 5_000_000, local_damping: float = 0.7,
        progress: _UcsProgress = None) -> UcsResult:
    """Runs a UCS test of `specimen` to its end (the specimen is not changed) and returns the
    `UcsResult`; `progress(UcsSample)` is called after every sample. The GIL is released
    while stepping; Ctrl-C raises `KeyboardInterrupt` (use `UcsTest` to continue an
    interrupted run).

    Options (SI units): `platen_speed` (m/s, each platen), `elastic_factor` (-, the speed
    multiplier until the first bond break; default the validated 8, or 4 for a specimen with
    pores; 1 = constant speed), `ramp_steps` (steps of the start-up ramp), `sample_every`
    (steps between samples), `platen_friction` (-, the platens' friction coefficient),
    `post_peak_fraction` (-, stop below this fraction of the peak; paper 0.8), `strain_cap`
    (-, stop at this axial strain at the latest), `stop_strain` (-, stop at this strain
    instead: elastic runs), `modulus_window` (-, `("peak_fraction", lo, hi)` with lo, hi as
    fractions of the peak, default (0.1, 0.5), or `("strain", lo, hi)` with axial strains
    (-): where E and nu are fitted), `damage_allowance` (-, the share of bonds that may break
    before the fit window ends), `max_steps` (steps at most), `local_damping` (-, PFC's local
    damping alpha in [0, 1)).
    """
    ...

class BendSample:
    """One sample of a bending test, as passed to a `progress` callback."""
    step: int
    """Step counter."""
    deflection: float
    """Pin displacement (m, downwards positive)."""
    load: float
    """Pin load (N; per metre of thickness at the default 1 m)."""
    cracks: int
    """Bonds broken so far."""

class BendResult:
    """The result of a bending test: peak load, bending strength, SENB fracture toughness, the
    load-deflection curve and the microcracks (SI units; loads per metre of thickness at the
    default 1 m).
    """
    peak_load: float
    """Peak pin load P (N)."""
    bending_strength: float
    """Bending strength 3 P S / (2 B W^2) (Pa)."""
    fracture_toughness: Optional[float]
    """Fracture toughness K_IC (Pa m^0.5) of a notched beam; None without a notch."""
    notch: Optional[Tuple[float, float, int]]
    """The notch as cut: (depth m, width m, particles removed), or None."""
    post_peak_stop: bool
    """True if the post-peak rule ended the run (False: deflection or step cap)."""
    steps: int
    """Steps of the recorded history."""
    seconds: float
    """Wall-clock seconds of stepping."""
    particles: int
    """Particles after notching."""
    step: _I64
    """Step of each sample (int64)."""
    deflection: _F64
    """Pin displacement per sample (m, downwards positive)."""
    load: _F64
    """Pin load per sample (N)."""
    reaction: _F64
    """Sum of the support reactions per sample (N)."""
    crack_count: _I64
    """Total bonds broken so far, per sample (int64)."""
    crack_positions: _F64
    """Microcrack midpoints (c, 2) (m)."""
    crack_angles: _F64
    """Microcrack orientations (c,) (rad)."""
    crack_modes: npt.NDArray[np.str_]
    """Microcrack failure modes (c,) as str: 'tensile' or 'shear'."""
    def to_json(self) -> str:
        """The full result as JSON text (the Rust `BendResult`)."""
        ...
    @staticmethod
    def from_json(text: str) -> BendResult:
        """A result from the text of `to_json()` (every float exact). Raises `ValueError` for
        text that is not one.
        """
        ...

_BendProgress = Optional[Callable[[BendSample], object]]

class BendTest:
    """A three-point bending test in progress (SENB with `notch_depth > 0`): the beam (pack it
    e.g. 3.6 x 0.75 mm) on two supports `span` apart, loaded at mid-span by a pin moving down
    at `pin_speed` (m/s). Run in parts with `run()`, like `UcsTest`.

    Options (SI units): `notch_depth` (m, 0 = plain 3PB), `notch_width` (m, 0 = two mean
    particle diameters), `notch_shape` ('slot': particles deleted; 'crack': bonds cut along
    the mid-span line), `span` (m), `pin_speed` (m/s), `elastic_factor` (-, the speed
    multiplier until the first break; default the validated 16 with a rewind; 1 = constant
    speed), `ramp_steps` (steps of the start-up ramp), `sample_every` (steps between
    samples), `contact_friction` (-, friction coefficient of the pin and supports),
    `post_peak_fraction` (-, stop below this fraction of the peak load), `deflection_cap`
    (-, pin travel over the beam depth at the latest), `max_steps` (steps at most),
    `local_damping` (-, PFC's local damping alpha in [0, 1)).
    """
    def __init__(self, specimen: Specimen, *, notch_depth: float = 0.0, notch_width: float = 0.0,
                 notch_shape: str = "slot", span: float = 3e-3, pin_speed: float = 0.05,
                 elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                 sample_every: int = 100, contact_friction: float = 0.0,
                 post_peak_fraction: float = 0.8, deflection_cap: float = 0.05,
                 max_steps: int = 20_000_000, local_damping: float = 0.7) -> None: ...
    def run(self, max_steps: Optional[int] = None, progress: _BendProgress = None) -> bool:
        """Steps until the test ends (or `max_steps` more steps), calling `progress(BendSample)`
        after samples; GIL released, Ctrl-C raises `KeyboardInterrupt`. Returns True once
        done.
        """
        ...
    steps: int
    """Steps taken."""
    done: bool
    """True once the test has ended."""
    world: World
    """A copy of the world in its current state (beam, supports and pin)."""
    def result(self) -> BendResult:
        """The result so far (final once `done`)."""
        ...

def three_point_bend(specimen: Specimen, *, span: float = 3e-3, pin_speed: float = 0.05,
                     elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                     sample_every: int = 100, contact_friction: float = 0.0,
                     post_peak_fraction: float = 0.8, deflection_cap: float = 0.05,
                     max_steps: int = 20_000_000, local_damping: float = 0.7,
                     progress: _BendProgress = None) -> BendResult:
    """Runs a three-point bending test of the beam `specimen` to its end and returns the
    `BendResult` (bending strength). Options (SI units) as `BendTest`, without the notch:
    `span` (m, between the supports), `pin_speed` (m/s), `elastic_factor` (-, the speed
    multiplier until the first break; default 16 with a rewind), `ramp_steps`,
    `sample_every` (steps), `contact_friction` (-, pin and supports), `post_peak_fraction`
    (-, of the peak load), `deflection_cap` (-, pin travel over the depth), `max_steps`,
    `local_damping` (-, alpha in [0, 1)).
    """
    ...
def senb(specimen: Specimen, *, notch_depth: float = 0.375e-3, notch_width: float = 0.0,
         notch_shape: str = "slot", span: float = 3e-3, pin_speed: float = 0.05,
         elastic_factor: Optional[float] = None, ramp_steps: int = 1000, sample_every: int = 100,
         contact_friction: float = 0.0, post_peak_fraction: float = 0.8,
         deflection_cap: float = 0.05, max_steps: int = 20_000_000, local_damping: float = 0.7,
         progress: _BendProgress = None) -> BendResult:
    """Runs a single-edge-notched-beam test and returns the `BendResult` with the fracture
    toughness K_IC (ASTM E399). Options (SI units) as `BendTest`: `notch_depth` (m, at
    mid-span; the paper's 0.375 mm by default), `notch_width` (m, 0 = two mean particle
    diameters), `notch_shape` ('slot' or 'crack'), `span` (m), `pin_speed` (m/s),
    `elastic_factor` (-, the speed multiplier until the first break), `ramp_steps`,
    `sample_every` (steps), `contact_friction` (-, pin and supports), `post_peak_fraction`
    (-, of the peak load), `deflection_cap` (-, pin travel over the depth), `max_steps`,
    `local_damping` (-, alpha in [0, 1)).
    """
    ...

class World:
    """A simulation state with its stepper. Build it (particles, bonds, walls), then `step(n)`.
    Arrays returned are copies: changing them does not change the world.

    `World(material=None, *, thickness=1.0, ...)`: an empty world of `material` (Table 2 if
    `None`), `thickness` t (m), `local_damping` (-, PFC's alpha in [0, 1)),
    `viscous_damping` (1/s), a fixed time step `dt` (s) or the automatic one (`dt=None`,
    `safety` (-) times the critical step), `gravity` (m/s^2), `skin_fraction` (-, the
    Verlet skin over the mean radius) and `runaway_fraction` (-, the displacement per step
    over the radius that stops a run as a blow-up).
    """
    def __init__(self, material: Optional[Material] = None, *, thickness: float = 1.0,
                 local_damping: float = 0.7, viscous_damping: float = 0.0,
                 dt: Optional[float] = None, safety: float = 0.8,
                 gravity: Tuple[float, float] = (0.0, 0.0), skin_fraction: float = 0.2,
                 runaway_fraction: float = 0.5) -> None: ...
    def add_particle(self, x: float, y: float, radius: float) -> int:
        """Adds a disk of `radius` (m) at `x` (m), `y` (m); returns its index."""
        ...
    def add_particles(self, positions: npt.ArrayLike, radii: npt.ArrayLike) -> _I64:
        """Adds disks at `positions` (an (n, 2) array, m) with `radii` (n,) (m); returns their
        indices. All or none are added: the input is checked first.
        """
        ...
    def install_bonds(self) -> int:
        """Bonds every pair of particles within the material's bond gap; returns the number of
        new bonds.
        """
        ...
    def add_bond(self, i: int, j: int) -> bool:
        """Bonds particles `i` and `j`; returns False if they were bonded already."""
        ...
    def add_wall(self, p0: Tuple[float, float], p1: Tuple[float, float],
                 velocity: Tuple[float, float] = (0.0, 0.0),
                 friction: Optional[float] = None) -> int:
        """Adds a rigid segment wall from `p0` (m) to `p1` (m) moving at `velocity` (m/s), with its
        own `friction` coefficient (-) or the material's (`friction=None`); returns its index.
        Particles touch the side to the left of p0 -> p1.
        """
        ...
    def set_wall_velocity(self, k: int, velocity: Tuple[float, float]) -> None:
        """Sets the `velocity` (m/s) of wall `k`."""
        ...
    def set_velocity(self, k: int, velocity: Tuple[float, float]) -> None:
        """Sets the `velocity` (m/s) of particle `k`."""
        ...
    def set_omega(self, k: int, omega: float) -> None:
        """Sets the angular velocity `omega` (rad/s) of particle `k`."""
        ...
    def set_fixity(self, k: int, x: bool = False, y: bool = False, rotation: bool = False) -> None:
        """Fixes (True) or frees the x, y and rotational velocity of particle `k`: a fixed
        degree of freedom keeps its velocity.
        """
        ...
    def step(self, n: int = 1) -> int:
        """Advances `n` steps with the GIL released, checking for Ctrl-C (and other signals)
        every few milliseconds: an interrupt stops after a whole step, leaving the world
        consistent, and raises `KeyboardInterrupt`. Returns the steps taken.
        """
        ...
    def __len__(self) -> int: ...
    positions: _F64
    """Positions (n, 2) (m)."""
    velocities: _F64
    """Velocities (n, 2) (m/s, half-step values of the leapfrog)."""
    forces: _F64
    """Forces of the last step (n, 2) (N)."""
    radii: _F64
    """Radii (n,) (m)."""
    masses: _F64
    """Masses (n,) (kg)."""
    angles: _F64
    """Rotation angles (n,) (rad)."""
    omegas: _F64
    """Angular velocities (n,) (rad/s)."""
    moments: _F64
    """Moments of the last step (n,) (N m)."""
    bond_pairs: _I64
    """Bonded particle pairs (m, 2) int64 (i < j), broken bonds included."""
    bond_normal: _F64
    """Bond normal forces (m,) (N, tension positive)."""
    bond_shear: _F64
    """Bond shear forces (m,) (N)."""
    bond_moment: _F64
    """Bond bending moments (m,) (N m)."""
    bond_broken: npt.NDArray[np.bool_]
    """True for broken bonds (m,)."""
    intact_bonds: int
    """Number of intact bonds."""
    broken_counts: Tuple[int, int]
    """Bonds broken so far, `(tensile, shear)`."""
    contact_count: int
    """Number of ball-ball contacts."""
    wall_points: _F64
    """Wall end points (k, 2, 2): `[k, 0]` is p0, `[k, 1]` p1 (m)."""
    wall_forces: _F64
    """Forces the particles exert on each wall in the last step (k, 2) (N)."""
    wall_displacements: _F64
    """Wall displacements since creation (k, 2) (m)."""
    crack_positions: _F64
    """Microcrack midpoints (c, 2) (m), in the order the bonds broke."""
    crack_angles: _F64
    """Microcrack orientations (c,) (rad, crack line from +x, in (-pi/2, pi/2])."""
    crack_modes: npt.NDArray[np.str_]
    """Microcrack failure modes (c,) as str: 'tensile' or 'shear'."""
    step_count: int
    """Steps taken."""
    time: float
    """Simulated time (s)."""
    dt: float
    """Current time step (s); 0 before the first step."""
    energies: dict
    """Energies (J): kinetic, bond_strain, contact_strain, damping_dissipated, wall_work."""
    material: Material
    """The world's material (a copy)."""
    def critical_timestep(self) -> float:
        """The critical time step of the current configuration (s)."""
        ...
    def check(self) -> None:
        """Raises `ValueError` if the state is inconsistent (array lengths, indices, radii,
        masses, material, configuration).
        """
        ...
    def to_json(self) -> str:
        """The whole state as JSON text; `World.from_json` continues bit-identically."""
        ...
    @staticmethod
    def from_json(text: str) -> World:
        """Reads a state written by `to_json`; raises `ValueError` if it is damaged."""
        ...
    def save(self, path: _Path) -> None:
        """Writes the state atomically to `path` (JSON checkpoint)."""
        ...
    @staticmethod
    def load(path: _Path) -> World:
        """Loads a checkpoint written by `save`."""
        ...
    def write_vtk(self, directory: _Path, stem: str = "snapshot", ascii: bool = False) -> list[str]:
        """Writes a ParaView snapshot: `<directory>/<stem>_{particles,bonds,cracks,walls}.vtp`
        (VTK XML PolyData; base64 or `ascii`), creating the directory. Returns the paths.
        """
        ...
    def copy(self) -> World:
        """A copy (with a fresh stepper; stepping it gives the same results)."""
        ...
    def contact_forces(self) -> Dict[str, npt.NDArray[Any]]:
        """The forces of the touching ball-ball contacts (for force chains), as a dict of arrays
        with one row per contact: `pairs` (m, 2) int64 particle indices `i < j`, `points`
        (m, 2) contact points (m), `normals` (m, 2) unit normals from `i` to `j`,
        `normal_force` (m,) (N, compression positive) and `shear_force` (m,) (N, along the
        normal turned by +90 degrees, on `j`). Forces per the world's thickness (1 m by
        default). Bonds carry their own forces (`bond_normal`, `bond_shear`, `bond_moment`).
        """
        ...
    def particle_stresses(self) -> _F64:
        """The Love-Weber stress of every particle (Pa, tension positive) as an (n, 3) array of
        `sigma_xx, sigma_yy, sigma_xy`, from its contacts, intact bonds and wall contacts over
        the disk's volume `pi R^2 t` (`dem_core::particle_stress`).
        """
        ...

class StaticUcsResult:
    """The result of a static UCS solve: E and nu fitted over the load steps' strain window,
    the load steps, and the displacement field of the last step (SI units, compression
    positive for the axial stress and strain).
    """
    youngs_modulus: float
    """Young's modulus (Pa): slope of the platen stress over the platen strain in the window."""
    poisson_ratio: float
    """Poisson's ratio (-): slope of lateral over axial strain in the window."""
    youngs_modulus_gauge: float
    """Young's modulus from the gauge bands' axial strain (Pa), same window."""
    axial_strain: _F64
    """Axial strain of each load step (-, from the initial platen gap, seating included)."""
    axial_stress: _F64
    """Axial stress of each load step (Pa, the mean of the two platens)."""
    lateral_strain: _F64
    """Lateral strain of each load step (-, expansion positive, from the side gauges)."""
    iterations: _I64
    """Active-set iterations (linear solves) of each load step."""
    displacements: _F64
    """Displacement of every particle at the last load step (m), shape (n, 2), in the
    specimen's particle order.
    """
    rotations: _F64
    """Rotation of every particle at the last load step (rad, counter-clockwise), shape (n,)."""
    dofs: int
    """Free degrees of freedom of the solve."""
    floating_held: int
    """Floating particles (rattlers) held in place."""
    strain_energy: float
    """Strain energy of the bonds and contacts at the last step (J)."""
    seconds: float
    """Wall-clock seconds of the solves (s)."""
    def summary(self) -> dict:
        """The whole result as a dict (the Rust `StaticUcsResult`: settings, load steps, counts;
        SI units), without the displacement field.
        """
        ...
    def to_json(self) -> str:
        """The result and the displacement field as JSON text (`{"result": ..., "field": ...}`,
        every float exact); `StaticUcsResult.from_json` reads it back.
        """
        ...
    @staticmethod
    def from_json(text: str) -> StaticUcsResult:
        """A result from the text of `to_json()`. Raises `ValueError` for text that is not one."""
        ...

def static_ucs(specimen: Specimen, *, strain: float = 1e-3, load_steps: int = 4,
               first_strain: Optional[float] = None, window: Tuple[float, float] = (0.0, 1.0),
               platen_friction: float = 0.0, contacts: str = "active-set") -> StaticUcsResult:
    """Solves the UCS test's elastic response of `specimen` statically (no time stepping): the
    platens of `ucs()` close by `strain` (-) in `load_steps` steps (>= 3) after seating on the
    specimen, and E and nu are fitted over the axial strain `window` (-, from the initial
    gap). `first_strain` (-) sets the strain of the first step (the others even from it to
    `strain`; `None`: even steps from zero). `platen_friction` (-) as in `ucs()`.
    `contacts`: `"active-set"` (contacts open, stick and slide with the load) or
    `"initial-tangent"` (the contacts touching at the start stick, gaps stay open). The GIL is released while
    solving. Raises `ValueError` naming a field out of range, `SimulationError` when the
    specimen has no single equilibrium.
    """
    ...

def modulus_ratio(scheme: str, p: npt.ArrayLike, q: npt.ArrayLike) -> _F64:
    """The effective Young's modulus ratios E/E0 (-) of a plate with randomly oriented
    elliptical holes at the pore contents `p` (-, paper eq 9) and eccentricities `q` (-, eq
    13), 1-D arrays (or lists) of equal length, by `scheme`: "mori-tanaka" (eq 14),
    "self-consistent" (eq 15), "non-interaction" or "differential" (the `homog` crate;
    Kachanov, Tsukrov & Shafiro 1994). Returns a float64 array. Raises `ValueError` for `p` outside [0, 1),
    `q < 0`, or the self-consistent scheme at `3p + q >= 1`.
    """
    ...

_StudyProgress = Optional[Callable[[Dict[str, Any]], object]]

def run_study(study: str, *, scale: str = "quick", seeds: Optional[int] = None, jobs: int = 1,
              out: Optional[_Path] = None, records: Optional[_Path] = None,
              levels: Optional[Sequence[str]] = None, allow_dirty: bool = False,
              root: Optional[_Path] = None, progress: _StudyProgress = None,
              verbose: bool = False) -> Dict[str, list]:
    """Runs a study and returns `{"files": [...], "tables": [...]}` (the files written, the
    tables a terminal would print). `study` is a shipped study's name (`"fig11"`, ...; the
    file `studies/<name>.json` under `root`) or the path of a study file. `scale` is
    `"quick"`, `"full"` or `"paper"`; `seeds` (the first K seeds) overrides the scale's;
    `jobs` runs in parallel. Runs are cached under `out` (default `<root>/studies/out`) and
    the committed records under `records` (default `<root>/studies/results`) are read
    first, so a study whose runs are all recorded redraws in seconds. `levels` picks
    sensitivity levels. `progress(event)` is called with a dict per event (`kind`:
    "study", "runs_planned", "run_finished" with `done`, `total`, `id`, `seconds` (s),
    `eta` (s); "wrote" with `path`; "table", "note" with `text`; each with the terminal's
    `line`); `verbose=True` writes those lines to `sys.stderr`. `root` (default: the current
    directory if it holds `studies/`, else the checkout the package was built in) is the
    folder holding `studies/`. The GIL is released while the study runs; an interrupted
    study keeps its finished runs and resumes when run again. Raises `ValueError` for a bad
    option or study file, `RuntimeError` when runs fail.
    """
    ...

def calibrate(targets: _Path, *, scale: str = "quick", seeds: Optional[int] = None,
              budget: Optional[int] = None, jobs: int = 1, out: Optional[_Path] = None,
              root: Optional[_Path] = None, progress: _StudyProgress = None,
              verbose: bool = False) -> Dict[str, Any]:
    """Calibrates micro-parameters against target macro-properties (the search of `cargo xtask
    calibrate`): `targets` is a targets file (`studies/targets/table1.json` and its kind),
    `scale` one of its scales, `seeds` (the first K seeds) overrides the scale's, `budget`
    (evaluations at most) the file's, `jobs` lab runs run in parallel. Lab runs are cached
    under `<out>/calibrate-<name>/<scale>/` (default `out`: `<root>/studies/out`), so a killed
    calibration run again replays its finished runs. `progress(event)` gets the study events
    as `run_study` does, plus one dict per evaluation (`kind` "evaluation", `index`,
    `variables`, `measured` (SI), `residuals` (in tolerance units), `cost`, `error`).
    Returns a dict: `name`, `status`, `material` (a `Material` with its genesis material,
    ready for `pack`), `best` (the index of the best evaluation), `unmet` (targets missed),
    `evaluations` (dicts as above), `seeds`, `seconds` (s), `dir` (the outputs). The GIL is
    released while it runs. Raises `ValueError` for a bad option or targets file.
    """
    ...

def biaxial(specimen: Specimen, confinement: float, *, platen_speed: float = 0.25,
            elastic_factor: Optional[float] = None, platen_friction: float = 0.0,
            sample_every: int = 100, relaxation: float = 0.5, max_speed: Optional[float] = None,
            progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """Confined (biaxial) compression of `specimen` at the confining stress `confinement`
    (sigma_3, Pa, >= 0): the specimen is brought to sigma_3 on all four sides, then loaded
    axially by the platens at `platen_speed` (m/s each; `elastic_factor` (-) times faster
    until the first break, default 8, 4 for a specimen with pores) to 80 % post-peak, the
    sides held at sigma_3 by servo walls (`relaxation` (-, in (0, 1)), at most `max_speed`
    (m/s; default 4 times the fastest platen speed, at least 1 m/s)); `platen_friction` (-)
    of the platens. Returns the UCS result as a dict, with
    `lateral_stress` (Pa, left and right wall per sample) and `properties.peak_stress`
    (sigma_1 at the peak, Pa). `progress(sigma_1)` is called after each sample.
    """
    ...

def brazilian(specimen: Specimen, diameter: float, *, platen_speed: float = 0.05,
              platen_friction: float = 0.0, sample_every: int = 100, drop_fraction: float = 0.5,
              progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """The Brazilian test: a disk of `diameter` (m) cut from the middle of `specimen` (at least
    as wide and high), compressed between flat platens at `platen_speed` (m/s each; their
    friction `platen_friction` (-)) to the
    first drop below `drop_fraction` (-) of the peak after the centre has cracked. Returns the
    result as a dict: `tensile_strength` = 2 P / (pi D t) (Pa), `peak_load` (N),
    `loading_line_share`, `centre_cracked`, the samples. `progress(load)` after each sample.
    """
    ...

def tension(specimen: Specimen, *, grip_speed: float = 0.05, grip_fraction: float = 0.1,
            sample_every: int = 100, drop_fraction: float = 0.5,
            progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """Direct tension of `specimen` pulled apart by its end layers (`grip_fraction` (-) of
    the height at each end, clamped) at `grip_speed` (m/s each) to the drop below
    `drop_fraction` (-) of the peak. Returns the result as a dict: `tensile_strength` (Pa), `youngs_modulus` (Pa,
    fitted over 10-50 % of the peak), the samples (strain over the gauge length between the
    grips). `progress(stress)` after each sample.
    """
    ...

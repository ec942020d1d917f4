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
    """A runaway or non-finite particle, or a genesis or placement stage that failed."""

class ContactParams:
    """Linear contact law (paper eq 4); immutable, change with replace()."""
    def __init__(self, emod: float = 211e9, kratio: float = 1.21, friction: float = 0.7,
                 damp_normal: float = 0.0, damp_shear: float = 0.0) -> None: ...
    emod: float  # effective modulus E* (Pa), read-only
    kratio: float  # normal-to-shear stiffness ratio (-)
    friction: float  # Coulomb friction coefficient (-)
    damp_normal: float  # normal dashpot critical damping ratio (-)
    damp_shear: float  # shear dashpot critical damping ratio (-)
    def replace(self, **fields: float) -> ContactParams: ...

class BondParams:
    """Linear parallel bond (paper eqs 5-8); immutable, change with replace()."""
    def __init__(self, emod: float = 211e9, kratio: float = 1.21, tensile_strength: float = 7.8e8,
                 cohesion: float = 5e9, friction_angle: float = 0.0, radius_multiplier: float = 1.0,
                 moment_factor: float = 1.0) -> None: ...
    emod: float  # bond modulus (Pa)
    kratio: float  # bond stiffness ratio (-)
    tensile_strength: float  # sigma_c (Pa)
    cohesion: float  # c (Pa)
    friction_angle: float  # phi (rad)
    radius_multiplier: float  # lambda (-)
    moment_factor: float  # beta (-)
    def replace(self, **fields: float) -> BondParams: ...

class Material:
    """Density (kg/m^3), contact and bond parameters, bond gap (m at resolution 1) and, for
    a calibrated set, the genesis material its specimens are packed with."""
    def __init__(self, density: float = 2600.0, contact: Optional[ContactParams] = None,
                 bond: Optional[BondParams] = None, bond_gap: float = 2e-7,
                 genesis: Optional[Material] = None) -> None: ...
    density: float
    bond_gap: float
    contact: ContactParams
    bond: BondParams
    genesis: Optional[Material]
    name: Optional[str]
    note: Optional[str]
    @staticmethod
    def table2() -> Material: ...
    @staticmethod
    def calibrated() -> Material: ...
    @staticmethod
    def calibrated_f2() -> Material: ...
    @staticmethod
    def calibrated_f4() -> Material: ...
    @staticmethod
    def calibrated_shear() -> Material: ...
    @staticmethod
    def shipped(name: str) -> Material: ...
    @staticmethod
    def shipped_names() -> list[str]: ...
    @staticmethod
    def from_json(text: str) -> Material: ...
    def to_json(self) -> str: ...
    def validate(self) -> None: ...
    def replace(self, **fields: object) -> Material: ...

class Pore:
    """An elliptical pore: centre (m), semi-axes a >= b (m), inclination theta (rad)."""
    def __init__(self, x: float, y: float, a: float, b: float, theta: float) -> None: ...
    centre: Tuple[float, float]
    a: float
    b: float
    theta: float
    aspect_ratio: float
    area: float
    def contains(self, x: float, y: float) -> bool: ...

class CarveReport:
    """What carving did: content p, eccentricity q, density 3p + q, removals."""
    pore_count: int
    specimen_area: float
    content: float
    eccentricity: float
    density: float
    overlapping_pairs: int
    pore_union_area: float
    union_content: float
    removed_particles: int
    remaining_particles: int
    removed_bonds: int
    removed_solid_area: float
    removed_solid_fraction: float
    def to_dict(self) -> dict: ...

class Specimen:
    """A packed, bonded specimen and the pores carved into it."""
    world: World  # a copy
    particles: int
    bonds: int
    width: float
    height: float
    area: float
    bounds: Tuple[float, float, float, float]
    resolution: float
    seed: int
    mean_radius: float
    report: dict
    pores: list[Pore]
    material: Material
    @staticmethod
    def load(path: _Path) -> Specimen: ...
    def save(self, path: _Path) -> None: ...
    def carve(self, pores: Sequence[Pore]) -> CarveReport: ...
    def copy(self) -> Specimen: ...

def pack(width: float = 2e-3, height: float = 4e-3, resolution: float = 1.0, seed: int = 1,
         material: Optional[Material] = None, *, porosity: float = 0.16,
         isotropic_stress: float = 20e6, r_min: float = 4.5e-6,
         radius_ratio: float = 1.5) -> Specimen: ...
def place_pores(specimen: Specimen, count: int, aspect_ratio: float, *, b2: Optional[float] = None,
                semi_minor: Optional[float] = None, content: Optional[float] = None, seed: int = 1,
                overlap: str = "allow", min_gap: float = 0.0, boundary: str = "centre_inside",
                max_tries: int = 10000,
                region: Optional[Tuple[float, float, float, float]] = None) -> list[Pore]: ...
def equal_content_b(b_ref: float, ar_ref: float, ar_target: float) -> float: ...
def table4() -> list[Tuple[int, int, float]]: ...

class UcsSample:
    step: int
    time: float
    axial_strain: float
    axial_stress: float
    lateral_strain: float
    cracks: int

class UcsResult:
    """Properties (Pa, -) and curves of a UCS test, compression positive."""
    youngs_modulus: Optional[float]
    poisson_ratio: Optional[float]
    youngs_modulus_gauge: Optional[float]
    poisson_ratio_gauge: Optional[float]
    ucs: float
    strain_at_peak: float
    crack_initiation_stress: Optional[float]
    first_break_stress: Optional[float]
    stop: str
    steps: int
    seconds: float
    particles: int
    bonds: int
    failure_mode: Optional[str]
    failure_letter: Optional[str]
    axial_fraction: Optional[float]
    step: _I64
    time: _F64
    strain: _F64
    stress: _F64
    lateral_strain: _F64
    gauge_strain: _F64
    cracks_tensile: _I64
    cracks_shear: _I64
    crack_count: _I64
    crack_positions: _F64
    crack_angles: _F64
    crack_lengths: _F64
    crack_modes: npt.NDArray[np.str_]
    crack_steps: _I64
    def to_json(self) -> str: ...
    def properties(self) -> dict: ...

_UcsProgress = Optional[Callable[[UcsSample], object]]

class UcsTest:
    """A UCS test that can be run in parts, interrupted and continued."""
    def __init__(self, specimen: Specimen, *, platen_speed: float = 0.25,
                 elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                 sample_every: int = 100, platen_friction: float = 0.0,
                 post_peak_fraction: float = 0.8, strain_cap: float = 0.02,
                 stop_strain: Optional[float] = None,
                 modulus_window: Optional[Tuple[str, float, float]] = None,
                 damage_allowance: float = 0.0, max_steps: int = 5_000_000,
                 local_damping: float = 0.7) -> None: ...
    def run(self, max_steps: Optional[int] = None, progress: _UcsProgress = None) -> bool: ...
    steps: int
    done: bool
    samples: int
    world: World
    def result(self) -> UcsResult: ...

def ucs(specimen: Specimen, *, platen_speed: float = 0.25, elastic_factor: Optional[float] = None,
        ramp_steps: int = 1000, sample_every: int = 100, platen_friction: float = 0.0,
        post_peak_fraction: float = 0.8, strain_cap: float = 0.02,
        stop_strain: Optional[float] = None,
        modulus_window: Optional[Tuple[str, float, float]] = None,
        damage_allowance: float = 0.0, max_steps: int = 5_000_000, local_damping: float = 0.7,
        progress: _UcsProgress = None) -> UcsResult: ...

class BendSample:
    step: int
    deflection: float
    load: float
    cracks: int

class BendResult:
    """Peak load (N), bending strength (Pa), K_IC (Pa m^0.5) and the load curve."""
    peak_load: float
    bending_strength: float
    fracture_toughness: Optional[float]
    notch: Optional[Tuple[float, float, int]]
    post_peak_stop: bool
    steps: int
    seconds: float
    particles: int
    step: _I64
    deflection: _F64
    load: _F64
    reaction: _F64
    crack_count: _I64
    crack_positions: _F64
    crack_angles: _F64
    crack_modes: npt.NDArray[np.str_]
    def to_json(self) -> str: ...

_BendProgress = Optional[Callable[[BendSample], object]]

class BendTest:
    """A three-point bending (or SENB, notch_depth > 0) test run in parts."""
    def __init__(self, specimen: Specimen, *, notch_depth: float = 0.0, notch_width: float = 0.0,
                 notch_shape: str = "slot", span: float = 3e-3, pin_speed: float = 0.05,
                 elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                 sample_every: int = 100, contact_friction: float = 0.0,
                 post_peak_fraction: float = 0.8, deflection_cap: float = 0.05,
                 max_steps: int = 20_000_000, local_damping: float = 0.7) -> None: ...
    def run(self, max_steps: Optional[int] = None, progress: _BendProgress = None) -> bool: ...
    steps: int
    done: bool
    world: World
    def result(self) -> BendResult: ...

def three_point_bend(specimen: Specimen, *, span: float = 3e-3, pin_speed: float = 0.05,
                     elastic_factor: Optional[float] = None, ramp_steps: int = 1000,
                     sample_every: int = 100, contact_friction: float = 0.0,
                     post_peak_fraction: float = 0.8, deflection_cap: float = 0.05,
                     max_steps: int = 20_000_000, local_damping: float = 0.7,
                     progress: _BendProgress = None) -> BendResult: ...
def senb(specimen: Specimen, *, notch_depth: float = 0.375e-3, notch_width: float = 0.0,
         notch_shape: str = "slot", span: float = 3e-3, pin_speed: float = 0.05,
         elastic_factor: Optional[float] = None, ramp_steps: int = 1000, sample_every: int = 100,
         contact_friction: float = 0.0, post_peak_fraction: float = 0.8,
         deflection_cap: float = 0.05, max_steps: int = 20_000_000, local_damping: float = 0.7,
         progress: _BendProgress = None) -> BendResult: ...

class World:
    """The low-level engine state with its stepper."""
    def __init__(self, material: Optional[Material] = None, *, thickness: float = 1.0,
                 local_damping: float = 0.7, viscous_damping: float = 0.0,
                 dt: Optional[float] = None, safety: float = 0.8,
                 gravity: Tuple[float, float] = (0.0, 0.0), skin_fraction: float = 0.2,
                 runaway_fraction: float = 0.5) -> None: ...
    def add_particle(self, x: float, y: float, radius: float) -> int: ...
    def add_particles(self, positions: npt.ArrayLike, radii: npt.ArrayLike) -> _I64: ...
    def install_bonds(self) -> int: ...
    def add_bond(self, i: int, j: int) -> bool: ...
    def add_wall(self, p0: Tuple[float, float], p1: Tuple[float, float],
                 velocity: Tuple[float, float] = (0.0, 0.0),
                 friction: Optional[float] = None) -> int: ...
    def set_wall_velocity(self, k: int, velocity: Tuple[float, float]) -> None: ...
    def set_velocity(self, k: int, velocity: Tuple[float, float]) -> None: ...
    def set_omega(self, k: int, omega: float) -> None: ...
    def set_fixity(self, k: int, x: bool = False, y: bool = False, rotation: bool = False) -> None: ...
    def step(self, n: int = 1) -> int: ...
    def __len__(self) -> int: ...
    positions: _F64
    velocities: _F64
    forces: _F64
    radii: _F64
    masses: _F64
    angles: _F64
    omegas: _F64
    moments: _F64
    bond_pairs: _I64
    bond_normal: _F64
    bond_shear: _F64
    bond_moment: _F64
    bond_broken: npt.NDArray[np.bool_]
    intact_bonds: int
    broken_counts: Tuple[int, int]
    contact_count: int
    wall_points: _F64
    wall_forces: _F64
    wall_displacements: _F64
    crack_positions: _F64
    crack_angles: _F64
    crack_modes: npt.NDArray[np.str_]
    step_count: int
    time: float
    dt: float
    energies: dict
    material: Material
    def critical_timestep(self) -> float: ...
    def check(self) -> None: ...
    def to_json(self) -> str: ...
    @staticmethod
    def from_json(text: str) -> World: ...
    def save(self, path: _Path) -> None: ...
    @staticmethod
    def load(path: _Path) -> World: ...
    def write_vtk(self, directory: _Path, stem: str = "snapshot", ascii: bool = False) -> list[str]: ...
    def copy(self) -> World: ...

def biaxial(specimen: Specimen, confinement: float, *, platen_speed: float = 0.25,
            elastic_factor: Optional[float] = None, platen_friction: float = 0.0,
            sample_every: int = 100, relaxation: float = 0.5, max_speed: Optional[float] = None,
            progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """Confined compression at sigma_3 = `confinement` (Pa) with servo side walls; the UCS
    result as a dict (Pa, m/s), with `lateral_stress` per sample."""
    ...

def brazilian(specimen: Specimen, diameter: float, *, platen_speed: float = 0.05,
              platen_friction: float = 0.0, sample_every: int = 100, drop_fraction: float = 0.5,
              progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """Brazilian test of a `diameter` (m) disk cut from `specimen`: `tensile_strength` =
    2 P / (pi D t) (Pa), `peak_load` (N), `split_through_centre`."""
    ...

def tension(specimen: Specimen, *, grip_speed: float = 0.05, grip_fraction: float = 0.1,
            sample_every: int = 100, drop_fraction: float = 0.5,
            progress: Optional[Callable[[float], object]] = None) -> Dict[str, Any]:
    """Direct tension between clamped end layers: `tensile_strength` (Pa) and
    `youngs_modulus` (Pa, over 10-50 % of the peak)."""
    ...

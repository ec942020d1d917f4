"""ceramdem: bonded-particle DEM of brittle SiC ceramics, from Python.

Pack a bonded specimen, carve random elliptical pores, run uniaxial compression or
bending tests and read the curves as numpy arrays; all quantities in SI units (m, Pa, s).
The engine is the Rust workspace of the same name; see README.md of this package.
"""

from ._native import (
    BendResult,
    BendSample,
    BendTest,
    BondParams,
    CarveReport,
    ContactParams,
    Material,
    Pore,
    SimulationError,
    Specimen,
    StaticUcsResult,
    UcsResult,
    UcsSample,
    UcsTest,
    World,
    biaxial,
    brazilian,
    calibrate,
    equal_content_b,
    modulus_ratio,
    pack,
    place_pores,
    run_study,
    senb,
    static_ucs,
    table4,
    tension,
    three_point_bend,
    ucs,
)

from . import records
from ._native import __version__

__all__ = [
    "BendResult",
    "BendSample",
    "BendTest",
    "BondParams",
    "CarveReport",
    "ContactParams",
    "Material",
    "Pore",
    "SimulationError",
    "Specimen",
    "StaticUcsResult",
    "UcsResult",
    "UcsSample",
    "UcsTest",
    "World",
    "records",
    "biaxial",
    "brazilian",
    "calibrate",
    "equal_content_b",
    "modulus_ratio",
    "pack",
    "place_pores",
    "run_study",
    "senb",
    "static_ucs",
    "table4",
    "tension",
    "three_point_bend",
    "ucs",
]

"""The Python API gives the Rust API's UCS result for the same inputs, bit for bit.

The reference is the example `ucs_reference` of this crate (Rust only), run with cargo; the
comparison is of the whole result (settings, every sample, every crack, the properties) as
parsed JSON, whose floats round-trip exactly. Only the wall-clock seconds differ.
"""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import ceramdem
from conftest import HEIGHT, RESOLUTION, SEED, WIDTH

CRATE = Path(__file__).resolve().parents[1]


def rust_example(name, *args):
    """Runs the example `name` of this crate and parses its JSON output. The examples are
    built for the whole workspace (`cargo build --workspace --examples`), so that the
    features resolve as for every other build (CI has built them already; `cargo run -p`
    would resolve this crate's alone and rebuild its dependencies)."""
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not on PATH: the Rust reference cannot be built")
    run = dict(cwd=CRATE, check=True, capture_output=True, text=True, timeout=900, env=os.environ)
    subprocess.run([cargo, "build", "--quiet", "--release", "--workspace", "--examples"], **run)
    meta = json.loads(subprocess.run([cargo, "metadata", "--format-version", "1", "--no-deps"], **run).stdout)
    binary = Path(meta["target_directory"]) / "release" / "examples" / name
    return json.loads(subprocess.run([str(binary), *map(str, args)], **run).stdout)


def rust_reference(*args):
    return rust_example("ucs_reference", *args)


def without_seconds(doc):
    doc = dict(doc)
    doc.pop("seconds")
    return doc


@pytest.mark.parametrize("pores", [0, 3])
def test_ucs_matches_the_rust_api_bit_for_bit(pores):
    ar, b2, pore_seed = 0.5, 30e-6, 2
    expected = rust_reference(WIDTH, HEIGHT, RESOLUTION, SEED, pores, ar, b2, pore_seed)
    s = ceramdem.pack(WIDTH, HEIGHT, RESOLUTION, SEED)
    if pores:
        s.carve(ceramdem.place_pores(s, pores, ar, b2=b2, seed=pore_seed))
    r = ceramdem.ucs(s)
    got = json.loads(r.to_json())
    assert without_seconds(got) == without_seconds(expected)
    # The attributes read the same numbers.
    p = expected["properties"]
    assert r.youngs_modulus == p["youngs_modulus"]
    assert r.poisson_ratio == p["poisson_ratio"]
    assert r.ucs == p["peak_stress"]
    assert r.crack_initiation_stress == p["crack_initiation_stress"]
    assert list(r.stress) == [s["axial_stress"] for s in expected["samples"]]



def test_the_static_solve_matches_the_rust_api_bit_for_bit():
    expected = rust_example("static_reference", WIDTH, HEIGHT, RESOLUTION, SEED)
    s = ceramdem.pack(WIDTH, HEIGHT, RESOLUTION, SEED)
    r = ceramdem.static_ucs(s)
    got = json.loads(r.to_json())
    for doc in (got, expected):
        doc["result"].pop("solve_seconds")
    assert got == expected
    assert r.youngs_modulus == expected["result"]["youngs_modulus"]
    assert [list(u) for u in r.displacements] == expected["field"]["displacement"]

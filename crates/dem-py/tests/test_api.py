"""Materials, specimens, pores, arrays (shapes, dtypes, SI units) and errors of ceramdem."""

import json

import numpy as np
import pytest

import ceramdem
from conftest import HEIGHT, RESOLUTION, WIDTH


def test_materials_table2_calibrated_and_json():
    t2 = ceramdem.Material.table2()
    assert t2.density == 2600.0 and t2.contact.emod == 211e9 and t2.bond.tensile_strength == 7.8e8
    assert t2.genesis is None
    cal = ceramdem.Material.calibrated()
    assert cal.name == "calibrated-f2" and cal.genesis == t2
    assert ceramdem.Material.shipped("calibrated") == ceramdem.Material.calibrated_f2()  # the old name
    assert cal.bond.tensile_strength != t2.bond.tensile_strength
    for name in ceramdem.Material.shipped_names():
        m = ceramdem.Material.shipped(name)
        assert ceramdem.Material.from_json(m.to_json()) == m
    assert ceramdem.Material.from_json(t2.to_json()) == t2
    m = t2.replace(density=3000.0, bond=t2.bond.replace(tensile_strength=1e9))
    assert (m.density, m.bond.tensile_strength, t2.density) == (3000.0, 1e9, 2600.0)
    with pytest.raises(AttributeError):
        t2.contact.emod = 1.0  # parameter objects are immutable: no silent no-op


def test_bad_input_raises_value_error_naming_the_field():
    cases = [
        (lambda: ceramdem.pack(coarsening=-1.0), "coarsening"),
        (lambda: ceramdem.pack(1e-3, 1e-3, 4.0, porosity=0.05), "porosity"),
        (lambda: ceramdem.Material().replace(density=-1.0), "material.density"),
        (lambda: ceramdem.ContactParams(kratio=0.0), "contact.kratio"),
        (lambda: ceramdem.BondParams(moment_factor=2.0), "bond.moment_factor"),
        (lambda: ceramdem.Material.from_json("{}"), "neither a Material nor a material set"),
        (lambda: ceramdem.Material.shipped("nope"), "material name"),
        (lambda: ceramdem.World(local_damping=1.5), "damping.local"),
        (lambda: ceramdem.World().add_particle(0.0, 0.0, -1e-6), "particle.radius"),
        (lambda: ceramdem.World().add_particles(np.zeros((2, 3)), [1e-6, 1e-6]), "positions.shape[1]"),
        (lambda: ceramdem.World().add_particles(np.zeros((2, 2)), [1e-6]), "radii.shape[0]"),
    ]
    for call, field in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert field in str(e.value), str(e.value)
    with pytest.raises(ValueError, match="invalid particle.radius = -1e-6: allowed finite and > 0"):
        ceramdem.World().add_particle(0.0, 0.0, -1e-6)  # the Rust message, word for word
    with pytest.raises(IndexError):
        ceramdem.World().set_velocity(3, (0.0, 0.0))


def test_bad_pore_and_test_options(small):
    with pytest.raises(ValueError, match="spec.aspect_ratio"):
        ceramdem.place_pores(small, 3, 2.0, b2=30e-6)
    with pytest.raises(ValueError, match="overlap"):
        ceramdem.place_pores(small, 3, 0.5, b2=30e-6, overlap="sometimes")
    with pytest.raises(ValueError, match="exactly one of"):
        ceramdem.place_pores(small, 3, 0.5, b2=30e-6, content=0.05)
    with pytest.raises(ValueError, match="platen_speed"):
        ceramdem.ucs(small, platen_speed=0.0)
    with pytest.raises(ValueError, match="stop.fraction"):
        ceramdem.UcsTest(small, post_peak_fraction=1.5)
    with pytest.raises(ValueError, match="notch_shape"):
        ceramdem.BendTest(small, notch_shape="v")
    with pytest.raises(FileNotFoundError):
        ceramdem.Specimen.load("/nonexistent/specimen.json")


def test_pores_by_b2_and_by_content(small):
    s = small.copy()
    pores = ceramdem.place_pores(s, 4, 0.2, b2=30e-6, seed=5, overlap="reject", min_gap=20e-6)
    assert len(pores) == 4
    b = ceramdem.equal_content_b(30e-6, 0.5, 0.2)
    assert all(p.b == b and p.aspect_ratio == pytest.approx(0.2) for p in pores)
    report = s.carve(pores)
    # Equal content: the same p as four Ar = 0.5 pores of b2 = 30 um (Table 3).
    assert report.content == pytest.approx(4 * 2 * np.pi * (30e-6) ** 2 / s.area, rel=1e-12)
    assert report.eccentricity > 0 and report.removed_particles > 0
    assert s.particles == small.particles - report.removed_particles and len(s.pores) == 4
    by_content = ceramdem.place_pores(small, 5, 0.5, content=0.04, seed=1, boundary="fully_inside")
    p = sum(q.area for q in by_content) / small.area
    assert p == pytest.approx(0.04, rel=1e-12)
    assert len(ceramdem.table4()) == 20


def test_world_arrays_shapes_dtypes_and_units(small):
    w = small.world
    n = len(w)
    assert n == small.particles
    for name in ("positions", "velocities", "forces"):
        a = getattr(w, name)
        assert a.shape == (n, 2) and a.dtype == np.float64, name
    for name in ("radii", "masses", "angles", "omegas", "moments"):
        a = getattr(w, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    # SI units: radii about 4.5-6.75 um times the resolution (the genesis scales them to the
    # exact porosity), in metres; positions inside the specimen; mass rho pi R^2 t, t = 1 m.
    assert 0.9 * 4.5e-6 * RESOLUTION <= w.radii.min() and w.radii.max() <= 1.1 * 6.75e-6 * RESOLUTION
    x0, y0, x1, y1 = small.bounds
    assert (x1 - x0, y1 - y0) == pytest.approx((WIDTH, HEIGHT))
    assert np.all((w.positions >= (x0, y0)) & (w.positions <= (x1, y1)))
    np.testing.assert_allclose(w.masses, 2600.0 * np.pi * w.radii**2, rtol=1e-12)
    pairs = w.bond_pairs
    assert pairs.dtype == np.int64 and pairs.shape == (len(w.bond_normal), 2)
    assert np.all(pairs[:, 0] < pairs[:, 1]) and pairs.max() < n
    assert w.bond_broken.dtype == np.bool_ and not w.bond_broken.any()
    assert w.intact_bonds == small.bonds


def test_ucs_result_arrays_and_units(porous):
    r = ceramdem.ucs(porous)
    k = len(r.stress)
    for name in ("strain", "stress", "time", "lateral_strain", "gauge_strain"):
        a = getattr(r, name)
        assert a.shape == (k,) and a.dtype == np.float64, name
    for name in ("step", "crack_count", "cracks_tensile", "cracks_shear"):
        assert getattr(r, name).dtype == np.int64, name
    np.testing.assert_array_equal(r.crack_count, r.cracks_tensile + r.cracks_shear)
    c = r.crack_count[-1]
    assert r.crack_positions.shape == (c, 2) and r.crack_angles.shape == (c,)
    assert set(r.crack_modes) <= {"tensile", "shear"} and len(r.crack_modes) == c
    assert np.all(np.abs(r.crack_angles) <= np.pi / 2 + 1e-12)
    # SI: E in Pa (SiC: hundreds of GPa), strength in Pa (hundreds of MPa to GPa), strain (-).
    assert 1e11 < r.youngs_modulus < 1e12
    assert 0.0 < r.poisson_ratio < 0.5
    assert 1e8 < r.ucs < 1e10 and r.ucs == r.stress.max()
    assert 0.0 < r.crack_initiation_stress < r.ucs
    assert 0.0 < r.strain.max() < 0.02
    assert r.stop == "PostPeak" and r.failure_mode in {
        "brittle fracture",
        "tensile-shear mix",
        "axial splitting",
        "undetermined",
    }
    assert json.loads(r.to_json())["properties"]["peak_stress"] == r.ucs


def test_specimen_save_load_round_trip(small, tmp_path):
    path = tmp_path / "specimen.json"
    small.save(str(path))
    back = ceramdem.Specimen.load(str(path))
    assert back.world.to_json() == small.world.to_json()
    assert back.bounds == small.bounds and back.report == small.report


def test_calibrated_material_packs_with_its_genesis():
    cal = ceramdem.Material.calibrated()
    s = ceramdem.pack(0.3e-3, 0.3e-3, 4.0, seed=3, material=cal)
    plain = ceramdem.pack(0.3e-3, 0.3e-3, 4.0, seed=3)
    assert s.material.bond == cal.bond and s.material.contact == cal.contact
    assert s.particles == plain.particles  # the same disks: the genesis material packed both


def test_world_build_step_checkpoint_and_vtk(tmp_path):
    w = ceramdem.World(local_damping=0.0)
    r = 5e-6
    w.add_particles([[0.0, 0.0], [2 * r, 0.0]], [r, r])
    assert w.install_bonds() == 1
    w.set_velocity(1, (0.01, 0.0))
    saved = w.to_json()
    assert w.step(100) == 100 and w.step_count == 100 and w.time > 0
    assert w.bond_normal[0] > 0.0  # an opening bond carries tension
    again = ceramdem.World.from_json(saved)
    again.step(100)
    assert again.to_json() == w.to_json()  # a checkpoint continues bit-identically
    w.save(str(tmp_path / "w.json"))
    assert ceramdem.World.load(str(tmp_path / "w.json")).to_json() == w.to_json()
    files = w.write_vtk(str(tmp_path / "vtk"), "snap")
    assert len(files) == 4 and all(f.exists() and f.suffix == ".vtp" for f in map(__import__("pathlib").Path, files))
    wall = w.add_wall((-1e-4, -2 * r), (1e-4, -2 * r))
    assert w.wall_points.shape == (1, 2, 2) and w.wall_forces.shape == (1, 2) and wall == 0


def test_bending_runs_in_parts():
    beam = ceramdem.pack(1.8e-3, 0.5e-3, 4.0, seed=1)
    t = ceramdem.BendTest(beam, span=1.5e-3)
    assert t.run(max_steps=500) is False and t.steps > 0
    r = t.result()
    assert r.load.dtype == np.float64 and r.deflection.shape == r.load.shape
    assert r.fracture_toughness is None


def test_biaxial_brazilian_and_tension(small):
    # Confined compression: the sides hold sigma_3 and the specimen is stronger than in UCS.
    free = ceramdem.ucs(small)
    r = ceramdem.biaxial(small, 50e6)
    assert r["stop"] == "PostPeak" and r["confining_steps"] > 0
    assert len(r["lateral_stress"]) == len(r["samples"])
    assert r["properties"]["peak_stress"] > free.ucs
    # A disk cut from the specimen's middle, and a bar pulled apart.
    b = ceramdem.brazilian(small, 0.5e-3)
    assert b["tensile_strength"] > 0 and b["peak_load"] > 0
    assert isinstance(b["split_through_centre"], bool)
    t = ceramdem.tension(small)
    assert t["tensile_strength"] > 0 and t["youngs_modulus"] > 0
    # Bad input names the field.
    with pytest.raises(ValueError, match="confinement.stress"):
        ceramdem.biaxial(small, -1.0)
    with pytest.raises(ValueError, match="diameter"):
        ceramdem.brazilian(small, 5e-3)

"""The library beyond the lab tests: the static elastic solve, contact forces and particle
stresses, specimens from one's own arrays or World, the specimen's world view, results that
round-trip through JSON, and the coarsening's old name."""

import json
import math
import warnings

import numpy as np
import pytest

import ceramdem
from conftest import HEIGHT, RESOLUTION, SEED, WIDTH


@pytest.fixture(scope="module")
def solved(small):
    return ceramdem.static_ucs(small)


def test_the_static_solve_gives_e_and_nu_near_the_dynamic_test(small, solved):
    assert solved.axial_strain.shape == (4,) and solved.displacements.shape == (small.particles, 2)
    assert solved.rotations.shape == (small.particles,)
    dynamic = ceramdem.ucs(small, stop_strain=1.5e-3, modulus_window=("strain", 2e-4, 1.2e-3))
    # Two independent computations of the same elastic response: a linear solve and a
    # time-stepped, damped test (docs/validation.md compares them at full size).
    assert solved.youngs_modulus == pytest.approx(dynamic.youngs_modulus, rel=0.10)
    assert solved.poisson_ratio == pytest.approx(dynamic.poisson_ratio, abs=0.05)


def test_the_displacement_field_is_the_fitted_strain(small, solved):
    # Linear elasticity: u_y falls linearly with height at the axial strain of the gauges.
    y = small.world.positions[:, 1]
    slope = np.polyfit(y, solved.displacements[:, 1], 1)[0]
    last = json.loads(solved.to_json())["result"]["curve"][-1]
    assert -slope == pytest.approx(last["gauge_axial_strain"], rel=0.15)


def test_static_results_round_trip_and_bad_options(solved, small):
    back = ceramdem.StaticUcsResult.from_json(solved.to_json())
    assert back.to_json() == solved.to_json() and back.youngs_modulus == solved.youngs_modulus
    with pytest.raises(ValueError, match="contacts"):
        ceramdem.static_ucs(small, contacts="frozen")
    with pytest.raises(ValueError, match="load_steps"):
        ceramdem.static_ucs(small, load_steps=2)
    with pytest.raises(ValueError, match="StaticUcsResult"):
        ceramdem.StaticUcsResult.from_json("{}")


def pair_world(r, overlap):
    w = ceramdem.World()
    w.add_particles(np.array([[0.0, 0.0], [2 * r - overlap, 0.0]]), [r, r])
    for k in range(2):
        w.set_fixity(k, True, True, True)
    w.step(1)
    return w


def test_contact_force_and_particle_stress_of_a_pressed_pair():
    r, overlap = 5e-6, 2e-8
    w = pair_world(r, overlap)
    c = w.contact_forces()
    assert c["pairs"].tolist() == [[0, 1]]
    # Equal disks, PFC's deformability method: kn = A E* / L = (2 t R) E* / (2 R) = t E*.
    force = 1.0 * ceramdem.Material.table2().contact.emod * overlap
    assert c["normal_force"][0] == pytest.approx(force, rel=1e-9)
    assert c["normals"][0].tolist() == pytest.approx([1.0, 0.0])
    # Love-Weber stress of disk 0: arm (d/2, 0) times the force on it (-F, 0) over pi R^2 t.
    d = 2 * r - overlap
    s = w.particle_stresses()
    assert s.shape == (2, 3)
    assert s[0, 0] == pytest.approx(-0.5 * d * force / (math.pi * r * r), rel=1e-9)
    assert s[0, 1] == 0.0 and s[0, 2] == 0.0


def test_specimen_from_arrays_bonds_by_gap_or_by_list():
    # A triangular lattice of equal touching disks.
    r, rows, cols = 10e-6, 6, 8
    pts = np.array([[2 * r * (i + 0.5 * (j % 2)), math.sqrt(3) * r * j] for j in range(rows) for i in range(cols)])
    radii = np.full(len(pts), r)
    gap = ceramdem.Material.table2().bond_gap
    # The pairs within the gap, counted by brute force (independent of the engine's search).
    d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=2)
    expected = {(i, j) for i in range(len(pts)) for j in range(i + 1, len(pts)) if d[i, j] - 2 * r <= gap}
    s = ceramdem.Specimen.from_arrays(pts, radii)
    assert s.particles == len(pts) and s.bonds == len(expected)
    assert {tuple(p) for p in s.world.bond_pairs.tolist()} == expected
    few = np.array([[0, 1], [1, 2]])
    t = ceramdem.Specimen.from_arrays(pts, radii, bonds=few)
    assert t.bonds == 2 and t.world.bond_pairs.tolist() == few.tolist()
    lo = pts.min(axis=0) - r
    assert s.bounds[:2] == pytest.approx(tuple(lo))
    with pytest.raises(ValueError, match="radii.shape"):
        ceramdem.Specimen.from_arrays(pts, radii[:-1])
    with pytest.raises(ValueError, match="coarsening"):
        ceramdem.Specimen.from_arrays(pts, radii, coarsening=0.0)
    with pytest.raises(ValueError, match="particle centre"):
        ceramdem.Specimen.from_arrays(pts, radii, bounds=(0.0, 0.0, 1e-5, 1e-5))


def test_a_specimen_from_its_own_world_tests_the_same(small):
    again = ceramdem.Specimen.from_world(small.world, coarsening=small.coarsening, bounds=small.bounds)
    assert ceramdem.static_ucs(again).youngs_modulus == ceramdem.static_ucs(small).youngs_modulus
    w = small.world.copy()
    w.add_wall((0.0, 0.0), (1.0, 0.0))
    with pytest.raises(ValueError, match="world.walls"):
        ceramdem.Specimen.from_world(w)


def test_the_world_view_is_shared_and_editing_it_warns(small):
    s = small.copy()
    view = s.world
    assert s.world is view  # no copy per access
    with pytest.warns(DeprecationWarning, match="Specimen.world"):
        view.set_velocity(0, (1.0, 0.0))
    fresh = s.world
    assert fresh is not view and fresh.velocities[0].tolist() == [0.0, 0.0]
    own = fresh.copy()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        own.set_velocity(0, (1.0, 0.0))  # a copy is one's own: no warning
    s.carve(ceramdem.place_pores(s, 2, 0.5, b2=30e-6, seed=3))
    assert len(s.world) == s.particles < len(fresh)


def test_ucs_and_bend_results_round_trip_through_json(porous, small):
    r = ceramdem.ucs(porous)
    back = ceramdem.UcsResult.from_json(r.to_json(), porous)
    assert back.to_json() == r.to_json() and back.failure_mode == r.failure_mode
    assert ceramdem.UcsResult.from_json(r.to_json()).failure_mode is None
    assert ceramdem.UcsResult.from_json(r.to_json()).ucs == r.ucs
    with pytest.raises(ValueError, match="UcsResult"):
        ceramdem.UcsResult.from_json("[1, 2]")
    beam = ceramdem.pack(1.8e-3, 0.4e-3, RESOLUTION, SEED)
    b = ceramdem.three_point_bend(beam, span=1.5e-3)
    assert ceramdem.BendResult.from_json(b.to_json()).to_json() == b.to_json()


def test_coarsening_is_the_new_name_and_resolution_still_works():
    with pytest.warns(DeprecationWarning, match="resolution"):
        old = ceramdem.pack(WIDTH, HEIGHT, resolution=RESOLUTION, seed=SEED)
    new = ceramdem.pack(WIDTH, HEIGHT, coarsening=RESOLUTION, seed=SEED)
    assert old.world.positions.tolist() == new.world.positions.tolist()
    assert new.coarsening == RESOLUTION
    with pytest.warns(DeprecationWarning, match="Specimen.resolution"):
        assert new.resolution == RESOLUTION
    with pytest.raises(ValueError, match="coarsening"):
        ceramdem.pack(WIDTH, HEIGHT, coarsening=2.0, resolution=2.0)
    with pytest.raises(ValueError, match="coarsening"):
        ceramdem.pack(coarsening=-1.0)


def test_modulus_ratio_is_the_papers_equations():
    p, q = np.array([0.0, 0.05, 0.1]), np.array([0.0, 0.01, 0.03])
    mt = ceramdem.modulus_ratio("mori-tanaka", p, q)
    assert mt.tolist() == pytest.approx(((1 - p) / (1 + 2 * p + q)).tolist(), rel=1e-15)  # eq 14
    sc = ceramdem.modulus_ratio("self-consistent", p, q)
    assert sc.tolist() == pytest.approx((1 - (3 * p + q)).tolist(), rel=1e-15)  # eq 15
    with pytest.raises(ValueError, match="scheme"):
        ceramdem.modulus_ratio("voigt", p, q)
    with pytest.raises(ValueError, match="q"):
        ceramdem.modulus_ratio("mori-tanaka", [0.1], [-1.0])

"""Shared fixtures of the ceramdem Python suite: small, coarse specimens packed once."""

import pytest

import ceramdem

# A 0.5 x 1 mm specimen at coarsening 4 (radii 18-27 um): about 260 disks, packed in well
# under a second; a UCS test of it runs to failure in about a second.
WIDTH, HEIGHT, RESOLUTION, SEED = 0.5e-3, 1e-3, 4.0, 1


@pytest.fixture(scope="session")
def small():
    """The intact small specimen (do not carve it: copy it first)."""
    return ceramdem.pack(WIDTH, HEIGHT, RESOLUTION, SEED)


@pytest.fixture
def porous(small):
    """A copy of the small specimen with three pores of Ar = 0.5 carved (b2 = 30 um)."""
    s = small.copy()
    s.carve(ceramdem.place_pores(s, 3, 0.5, b2=30e-6, seed=2))
    return s

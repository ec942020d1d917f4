"""A UCS test of a porous SiC specimen from Python.

Packs the pore studies' quick specimen (1 x 2 mm at coarsening 2: radii 9-13.5 um, so a
b2 = 40 um pore spans several particles; at coarsening 4 it would span about two), carves 20
random elliptical pores of aspect ratio 0.5 (Table 4's b2 = 40 um), runs uniaxial compression
to 80 % past the peak at the quick scale's 0.125 m/s (the paper scale's strain rate; at
0.25 m/s this specimen reads its UCS a few per cent high), prints E, nu and the strength,
and plots the stress-strain and crack-count curves with matplotlib if it is installed (in
Jupyter the plot shows inline; elsewhere it is also saved to ucs_curve.png). About half a
minute:

    pip install ./crates/dem-py && python examples/python/ucs_curve.py
"""

import sys
import time

import ceramdem


def main() -> None:
    t0 = time.perf_counter()
    specimen = ceramdem.pack(width=1e-3, height=2e-3, coarsening=2.0, seed=1)
    # As the pore studies: pores at least two smallest radii apart, centres in the specimen.
    min_gap = 2 * specimen.world.radii.min()
    pores = ceramdem.place_pores(specimen, 20, 0.5, b2=40e-6, seed=1, overlap="reject", min_gap=min_gap)
    carved = specimen.carve(pores)
    print(f"{specimen}: pore content p = {carved.content:.4f}, eccentricity q = {carved.eccentricity:.4f}")

    def progress(s: ceramdem.UcsSample) -> None:
        if s.step % 5000 == 0:
            print(f"  step {s.step:>7}  strain {s.axial_strain:.5f}  stress {s.axial_stress / 1e6:8.1f} MPa"
                  f"  cracks {s.cracks}", file=sys.stderr)

    r = ceramdem.ucs(specimen, platen_speed=0.125, progress=progress)
    print(f"E   = {r.youngs_modulus / 1e9:.1f} GPa")
    print(f"nu  = {r.poisson_ratio:.3f}")
    ci = r.crack_initiation_stress
    initiation = "no crack before the peak" if ci is None else f"crack initiation {ci / 1e6:.1f} MPa"
    print(f"UCS = {r.ucs / 1e6:.1f} MPa ({initiation})")
    print(f"failure mode: {r.failure_mode}; {r.crack_count[-1]} microcracks; "
          f"{time.perf_counter() - t0:.1f} s")

    try:
        # No backend is forced: matplotlib picks a non-interactive one where there is no
        # display, and Jupyter's inline one in a notebook.
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(r.strain * 100, r.stress / 1e6, color="C0")
    ax.set_xlabel("axial strain (%)")
    ax.set_ylabel("axial stress (MPa)", color="C0")
    twin = ax.twinx()
    twin.plot(r.strain * 100, r.crack_count, color="C3")
    twin.set_ylabel("microcracks", color="C3")
    ax.set_title(f"UCS, 20 pores of Ar = 0.5 (p = {carved.content:.3f})")
    fig.tight_layout()
    fig.savefig("ucs_curve.png", dpi=120)
    print("wrote ucs_curve.png")


if __name__ == "__main__":
    main()

"""Pictures of runs with matplotlib (optional: ``pip install ceramdem[plot]``).

Each function draws into the Axes it is given (or a new Figure) and returns the Figure, so
it shows inline in Jupyter and saves with ``fig.savefig(...)``; nothing here chooses a
backend. Inputs are a committed record (:mod:`ceramdem.records`) or plain arrays, SI units;
the axes are labelled in mm and MPa.

- :func:`crack_map`: the microcracks as short segments (tensile blue, shear red) over the
  pores, optionally with a mode label;
- :func:`rose`: the rose diagram of the crack orientations;
- :func:`curves`: stress-strain and crack count against strain;
- :func:`modulus_against_density`: E/E0 against pore density beside the homogenisation curves.
"""

from __future__ import annotations

from typing import Dict, List, Optional, Sequence

import numpy as np

from . import records as _records

TENSILE = "#1f5fa8"
SHEAR = "#c8302b"


def _pyplot():
    try:
        import matplotlib.pyplot as plt
    except ImportError:
        raise ImportError("ceramdem.plot needs matplotlib: pip install 'ceramdem[plot]'") from None
    return plt


def _axes(ax, **subplot):
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(**subplot)
        return fig, ax
    return ax.figure, ax


def pore_dicts(specimen) -> List[dict]:
    """The pores carved into a :class:`ceramdem.Specimen` as the dicts :func:`crack_map`
    draws (centre, a, b in m; theta in rad)."""
    return [{"centre": p.centre, "a": p.a, "b": p.b, "theta": p.theta} for p in specimen.pores]


def _result_cracks(result) -> Dict[str, np.ndarray]:
    xy = np.asarray(result.crack_positions, dtype=float).reshape(-1, 2)
    return {
        "x": xy[:, 0],
        "y": xy[:, 1],
        "angle": np.asarray(result.crack_angles, dtype=float),
        "length": np.asarray(result.crack_lengths, dtype=float),
        "shear": np.asarray(result.crack_modes) == "shear",
    }


def crack_map(
    source,
    ax=None,
    *,
    specimen: Optional[Sequence[float]] = None,
    pores: Optional[Sequence[dict]] = None,
    mode: Optional[str] = None,
    title: Optional[str] = None,
):
    """Draws a crack map.

    ``source`` is a :class:`ceramdem.records.Record` of a strength run (its cracks, pores,
    specimen rectangle and rule mode are taken from it), a :class:`ceramdem.UcsResult` (its
    cracks and failure letter; pass ``specimen=s.bounds`` and ``pores=pore_dicts(s)``), or a
    dict of crack arrays as
    :func:`ceramdem.records.cracks` returns (``x``, ``y``, ``angle``, ``length`` in m and
    rad, ``shear``). ``specimen`` is ``(x0, y0, x1, y1)`` in m, ``pores`` a list of
    ``{"centre": (x, y), "a": .., "b": .., "theta": ..}`` (m, rad), ``mode`` a label drawn in
    the corner (e.g. ``"C"``). Returns the Figure.
    """
    if isinstance(source, _records.Record):
        cracks = _records.cracks(source)
        if cracks is None:
            raise ValueError(f"{source.path}: this record keeps no crack list (record version 1, or not a strength run)")
        run = source.run
        if specimen is None and "specimen" in run:
            s = run["specimen"]
            specimen = (*s["min"], *s["max"])
        if pores is None:
            pores = run.get("pores", [])
        if mode is None:
            mode = _records.row(source).get("mode")
        if title is None:
            title = source.id
    elif hasattr(source, "crack_positions"):
        # A UcsResult of the engine: its crack arrays.
        cracks = _result_cracks(source)
        if mode is None:
            mode = getattr(source, "failure_letter", None)
    else:
        cracks = source
    fig, ax = _axes(ax, figsize=(4, 7))
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Ellipse, Rectangle

    x, y = np.asarray(cracks["x"]), np.asarray(cracks["y"])
    half = 0.5 * np.asarray(cracks["length"])
    dx, dy = half * np.cos(cracks["angle"]), half * np.sin(cracks["angle"])
    segments = np.stack([np.stack([x - dx, y - dy], -1), np.stack([x + dx, y + dy], -1)], 1) * 1e3
    shear = np.asarray(cracks["shear"], dtype=bool)
    colours = np.where(shear[:, None], np.array([[0.78, 0.19, 0.17, 1.0]]), np.array([[0.12, 0.37, 0.66, 1.0]]))
    ax.add_collection(LineCollection(segments, colors=colours, linewidths=1.2))
    for p in pores or []:
        cx, cy = p["centre"]
        ax.add_patch(
            Ellipse(
                (cx * 1e3, cy * 1e3), 2e3 * p["a"], 2e3 * p["b"], angle=np.degrees(p["theta"]),
                facecolor="0.85", edgecolor="0.4", linewidth=0.6,
            )
        )
    if specimen is not None:
        x0, y0, x1, y1 = (v * 1e3 for v in specimen)
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="k", linewidth=0.8))
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
    else:
        ax.autoscale()
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    n_shear = int(shear.sum())
    ax.plot([], [], color=TENSILE, label=f"tensile ({len(shear) - n_shear})")
    ax.plot([], [], color=SHEAR, label=f"shear ({n_shear})")
    ax.legend(loc="upper right", fontsize=7, frameon=True)
    if mode:
        ax.text(0.03, 0.97, f"mode {mode}", transform=ax.transAxes, va="top", fontsize=9,
                bbox=dict(facecolor="white", edgecolor="0.5", boxstyle="round"))
    if title:
        ax.set_title(title, fontsize=9)
    return fig


def rose(source, ax=None, *, bins: int = 18, title: Optional[str] = None):
    """The rose diagram of the crack orientations (0-180 deg, both halves drawn), from a
    record or a dict of crack arrays; bars are crack counts per ``bins`` sectors."""
    cracks = _records.cracks(source) if isinstance(source, _records.Record) else source
    if cracks is None:
        raise ValueError("this record keeps no crack list")
    plt = _pyplot()
    if ax is None:
        fig = plt.figure(figsize=(4, 4))
        ax = fig.add_subplot(projection="polar")
    fig = ax.figure
    angle = np.mod(np.asarray(cracks["angle"]), np.pi)
    counts, edges = np.histogram(angle, bins=bins, range=(0.0, np.pi))
    width = np.pi / bins
    for offset in (0.0, np.pi):
        ax.bar(edges[:-1] + offset, counts, width=width, align="edge", color=TENSILE, edgecolor="white")
    ax.set_yticklabels([])
    ax.set_title(title or f"crack orientations ({len(angle)} cracks)", fontsize=9)
    return fig


def curves(source, ax=None, *, title: Optional[str] = None):
    """Axial stress and the crack count against axial strain (twin axes), from a record of
    a strength run, a :class:`ceramdem.UcsResult`, or an ``(n, 3)`` array (strain, stress
    MPa, cracks)."""
    if isinstance(source, _records.Record):
        data = _records.curve(source)
    elif hasattr(source, "stress") and hasattr(source, "strain"):
        # A UcsResult of the engine: its samples (stress in MPa, as the records hold it).
        data = np.column_stack([source.strain, np.asarray(source.stress) / 1e6, source.crack_count])
    else:
        data = np.asarray(source, dtype=float)
    if data.size == 0:
        raise ValueError("no curve to draw")
    fig, ax = _axes(ax, figsize=(6, 4))
    ax.plot(data[:, 0] * 100, data[:, 1], color="k", label="axial stress")
    ax.set_xlabel("axial strain (%)")
    ax.set_ylabel("axial stress (MPa)")
    twin = ax.twinx()
    twin.plot(data[:, 0] * 100, data[:, 2], color=TENSILE, linestyle="--", label="microcracks")
    twin.set_ylabel("microcracks", color=TENSILE)
    if title or isinstance(source, _records.Record):
        ax.set_title(title or source.id, fontsize=9)
    return fig


def modulus_against_density(
    density: Sequence[float],
    ratio: Sequence[float],
    ax=None,
    *,
    ratio_sd: Optional[Sequence[float]] = None,
    schemes: Optional[Dict[str, tuple]] = None,
    label: str = "DEM",
):
    """E/E0 against the pore density ``3p + q`` (Fig 13): the measured points (with s.d.
    bars if given) and, per scheme name, a curve given as ``(densities, ratios)`` (for
    example Mori-Tanaka and self-consistent from the homogenisation crate)."""
    fig, ax = _axes(ax, figsize=(6, 4))
    ax.errorbar(density, ratio, yerr=ratio_sd, fmt="o", color="k", capsize=2, label=label)
    for k, (name, (x, y)) in enumerate((schemes or {}).items()):
        ax.plot(x, y, label=name, color=f"C{k}")
    ax.set_xlabel("pore density 3p + q")
    ax.set_ylabel("E / E0")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    return fig

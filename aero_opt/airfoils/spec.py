"""One airfoil spec string everywhere: ``naca:2412``, ``uiuc:clarky`` or a path."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from aero_opt.airfoils import uiuc
from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.naca import naca
from aero_opt.airfoils.readers import read_dat, read_point_cloud
from aero_opt.errors import GeometryError

POINT_CLOUD_SUFFIXES = (".xyz", ".csv")


def load_airfoil(spec: str, n_points: int = 601) -> Airfoil:
    """Load an ordered airfoil outline from a spec, normalised to unit chord.

    Args:
        spec: ``naca:XXXX``/``naca:XXXXX``, ``uiuc:NAME`` or a ``.dat`` path.
        n_points: Points of the analytic NACA outline (ignored for files).

    Returns:
        The outline with LE at (0, 0) and TE at (1, 0), checked for self-crossing.
    """
    kind, _, value = spec.partition(":")
    if kind == "naca" and value:
        return naca(value, n_points=n_points)
    if kind == "uiuc" and value:
        return uiuc.load(value).normalized().validated()
    path = Path(spec)
    if path.suffix.lower() in POINT_CLOUD_SUFFIXES:
        foil = order_point_cloud(load_points(spec), name=path.stem)
        try:
            return foil.validated()
        except GeometryError as exc:
            raise GeometryError(f"{spec}: could not order this point cloud into one outline ({exc}); "
                                "sample it more densely or give an ordered .dat file") from None
    if not path.exists():
        raise GeometryError(f"{spec}: not a file, and not a spec of the form naca:XXXX or uiuc:NAME")
    return read_dat(path).normalized().validated()


def load_points(spec: str) -> np.ndarray:
    """Load any spec as a surface point set: ``(n, 2)``, normalised to unit chord.

    Point clouds (``.xyz``/``.csv``) carry no order: they are normalised with
    the trailing edge at the largest-x point and the leading edge at the point
    farthest from it.
    """
    path = Path(spec)
    if path.suffix.lower() not in POINT_CLOUD_SUFFIXES:
        return load_airfoil(spec).coords.copy()
    pts = read_point_cloud(path)
    te = pts[int(np.argmax(pts[:, 0]))]
    le = pts[int(np.argmax(np.linalg.norm(pts - te, axis=1)))]
    chord_vec = te - le
    chord = float(np.linalg.norm(chord_vec))
    if chord <= 1e-12:
        raise GeometryError(f"{spec}: zero chord")
    c, s = chord_vec / chord
    rot = np.array([[c, s], [-s, c]])
    return (pts - le) @ rot.T / chord


def order_point_cloud(points: np.ndarray, name: str = "point cloud", bins: int = 20) -> Airfoil:
    """Order a normalised, unordered surface point cloud into a Selig outline.

    Points above an estimated mean camber line (mid-way between the highest
    and lowest point in each of ``bins`` chordwise bins) form the upper
    surface, sorted from the trailing edge forward; the rest form the lower
    surface, sorted from the leading edge back. The outline is closed at the
    trailing edge.
    """
    x, y = points[:, 0], points[:, 1]
    edges = np.linspace(x.min(), x.max(), bins + 1)
    which = np.clip(np.digitize(x, edges) - 1, 0, bins - 1)
    mid = np.full(bins, np.nan)
    for b in range(bins):
        sel = which == b
        if sel.any():
            mid[b] = 0.5 * (y[sel].max() + y[sel].min())
    centres = 0.5 * (edges[1:] + edges[:-1])
    ok = np.isfinite(mid)
    # The camber line passes through the leading and trailing edges.
    xs = np.concatenate([[x.min()], centres[ok][1:-1], [x.max()]])
    ys = np.concatenate([[y[np.argmin(x)]], mid[ok][1:-1], [y[np.argmax(x)]]])
    camber = np.interp(x, xs, ys)
    le = int(np.argmin(x))
    te = int(np.argmax(x))
    upper = (y >= camber) & (np.arange(len(x)) != le) & (np.arange(len(x)) != te)
    lower = (y < camber) & (np.arange(len(x)) != le) & (np.arange(len(x)) != te)
    up = np.flatnonzero(upper)[np.argsort(-x[upper])]
    lo = np.flatnonzero(lower)[np.argsort(x[lower])]
    order = np.concatenate([[te], up, [le], lo, [te]])
    return Airfoil(name=name, coords=points[order])

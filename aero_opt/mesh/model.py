"""The 2D CFD mesh model: vertices, polygon cells, surface loop, boundary, movable mask."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from aero_opt.errors import MeshError
from aero_opt.io_utils import atomic_write

FORMAT_VERSION = 1


@dataclass(frozen=True, eq=False)
class Mesh:
    """A 2D mesh around one airfoil (paper Sec. III.A: M = {V, E}).

    Attributes:
        vertices: ``(N, 2)`` float64 vertex positions.
        cell_vertices: ``(L,)`` int64, the vertex loops of all cells,
            concatenated; each loop is counter-clockwise.
        cell_offsets: ``(C + 1,)`` int64; cell ``c`` is
            ``cell_vertices[cell_offsets[c]:cell_offsets[c + 1]]``.
        surface: ``(S,)`` int64, the airfoil surface vertices V^S as a closed
            loop in Selig order (trailing edge, upper surface, leading edge,
            lower surface); consecutive entries form E^S.
        farfield: ``(F,)`` int64, the inflow/outflow boundary vertices V^IO.
        movable: ``(N,)`` bool, the deformation area; other vertices are frozen.
        name: Template or mesh name.
        meta: Free-form JSON-serialisable information (generator settings).
    """

    vertices: np.ndarray
    cell_vertices: np.ndarray
    cell_offsets: np.ndarray
    surface: np.ndarray
    farfield: np.ndarray
    movable: np.ndarray
    name: str = "mesh"
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        conv = {
            "vertices": np.float64, "cell_vertices": np.int64, "cell_offsets": np.int64,
            "surface": np.int64, "farfield": np.int64, "movable": bool,
        }  # fmt: skip
        for key, dtype in conv.items():
            arr = np.ascontiguousarray(getattr(self, key), dtype=dtype)
            arr.setflags(write=False)
            object.__setattr__(self, key, arr)
        self._check()

    # ------------------------------------------------------------------ checks
    def _check(self) -> None:
        v, cv, co = self.vertices, self.cell_vertices, self.cell_offsets
        n = len(v)
        if v.ndim != 2 or v.shape[1] != 2:
            raise MeshError(f"{self.name}: vertices must have shape (N, 2) (got {v.shape})")
        if not np.isfinite(v).all():
            raise MeshError(f"{self.name}: vertices contain NaN or inf")
        if co.ndim != 1 or len(co) < 2 or co[0] != 0 or co[-1] != len(cv) or np.any(np.diff(co) < 3):
            raise MeshError(f"{self.name}: cell_offsets must start at 0, end at len(cell_vertices), and give >= 3 vertices per cell")
        for key in ("cell_vertices", "surface", "farfield"):
            arr = getattr(self, key)
            if arr.size and (arr.min() < 0 or arr.max() >= n):
                raise MeshError(f"{self.name}: {key} refers to vertex {int(arr.max())} but the mesh has {n} vertices")
        if self.movable.shape != (n,):
            raise MeshError(f"{self.name}: movable must have shape ({n},) (got {self.movable.shape})")
        if len(self.surface) < 3:
            raise MeshError(f"{self.name}: the airfoil surface loop needs at least 3 vertices")

    # ------------------------------------------------------------ properties
    @property
    def n_vertices(self) -> int:
        return int(len(self.vertices))

    @property
    def n_cells(self) -> int:
        return int(len(self.cell_offsets) - 1)

    @cached_property
    def cell_sizes(self) -> np.ndarray:
        """``(C,)`` number of vertices of each cell."""
        return np.diff(self.cell_offsets)

    def cell(self, c: int) -> np.ndarray:
        return self.cell_vertices[self.cell_offsets[c] : self.cell_offsets[c + 1]]

    def cells(self) -> list[np.ndarray]:
        return np.split(self.cell_vertices, self.cell_offsets[1:-1])

    @cached_property
    def half_edges(self) -> tuple[np.ndarray, np.ndarray]:
        """Directed cell edges ``(L, 2)`` (counter-clockwise in their cell) and the owning cell ``(L,)``."""
        cv, co = self.cell_vertices, self.cell_offsets
        nxt = np.arange(1, len(cv) + 1)
        nxt[co[1:] - 1] = co[:-1]
        cell_of = np.repeat(np.arange(self.n_cells), self.cell_sizes)
        return np.column_stack([cv, cv[nxt]]), cell_of

    @cached_property
    def edges(self) -> np.ndarray:
        """Unique undirected edges ``(E, 2)`` with ``edges[:, 0] < edges[:, 1]``."""
        he, _ = self.half_edges
        return np.unique(np.sort(he, axis=1), axis=0)

    @cached_property
    def boundary_half_edges(self) -> np.ndarray:
        """Directed edges ``(B, 2)`` that belong to exactly one cell (domain boundary)."""
        he, _ = self.half_edges
        key = np.sort(he, axis=1)
        _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        if counts.max() > 2:
            raise MeshError(f"{self.name}: an edge is shared by more than two cells")
        return he[counts[inv.ravel()] == 1]

    @property
    def surface_edges(self) -> np.ndarray:
        """E^S: ``(S, 2)`` consecutive surface-loop pairs."""
        return np.column_stack([self.surface, np.roll(self.surface, -1)])

    def surface_points(self) -> np.ndarray:
        """Surface vertex positions in loop order: ``(S, 2)``."""
        return self.vertices[self.surface]

    def signed_areas(self) -> np.ndarray:
        """``(C,)`` shoelace area of each cell (positive for counter-clockwise)."""
        return signed_cell_areas(self.vertices, self.cell_vertices, self.cell_offsets)

    def with_vertices(self, vertices: np.ndarray, name: str | None = None) -> "Mesh":
        """Same topology with new vertex positions ``(N, 2)``."""
        if np.shape(vertices) != self.vertices.shape:
            raise MeshError(f"{self.name}: new vertices must have shape {self.vertices.shape} (got {np.shape(vertices)})")
        return Mesh(vertices, self.cell_vertices, self.cell_offsets, self.surface, self.farfield,
                    self.movable, name or self.name, dict(self.meta))  # fmt: skip

    def summary(self) -> dict:
        sizes = np.bincount(self.cell_sizes)
        return {
            "name": self.name,
            "vertices": self.n_vertices,
            "cells": self.n_cells,
            "cell_types": {str(k): int(c) for k, c in enumerate(sizes) if c},
            "edges": int(len(self.edges)),
            "surface_vertices": int(len(self.surface)),
            "farfield_vertices": int(len(self.farfield)),
            "movable_vertices": int(self.movable.sum()),
        }

    # ------------------------------------------------------------- save/load
    def save(self, path: str | Path) -> Path:
        """Save to one ``.npz`` file; :func:`load_mesh` restores it exactly."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(path.suffix + ".npz") if path.suffix else path.with_suffix(".npz")
        header = json.dumps({"format": "aero-opt-mesh", "version": FORMAT_VERSION, "name": self.name, "meta": self.meta})

        def write(tmp: Path) -> None:
            with open(tmp, "wb") as fh:
                np.savez_compressed(
                    fh, header=np.array(header), vertices=self.vertices, cell_vertices=self.cell_vertices,
                    cell_offsets=self.cell_offsets, surface=self.surface, farfield=self.farfield, movable=self.movable,
                )  # fmt: skip

        return atomic_write(path, write)


def load_mesh(path: str | Path) -> Mesh:
    """Load a mesh written by :meth:`Mesh.save`."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as data:
            header = json.loads(str(data["header"]))
            if header.get("format") != "aero-opt-mesh":
                raise MeshError(f"{path}: not an aero-opt mesh file")
            if header.get("version") != FORMAT_VERSION:
                raise MeshError(f"{path}: mesh format version {header.get('version')} (expected {FORMAT_VERSION})")
            arrays = {k: data[k] for k in ("vertices", "cell_vertices", "cell_offsets", "surface", "farfield", "movable")}
    except FileNotFoundError:
        raise MeshError(f"{path}: no such file") from None
    except (OSError, ValueError, KeyError) as exc:
        raise MeshError(f"{path}: not a readable aero-opt mesh file ({exc})") from None
    return Mesh(**arrays, name=header.get("name", path.stem), meta=header.get("meta", {}))


def signed_cell_areas(vertices: np.ndarray, cell_vertices: np.ndarray, cell_offsets: np.ndarray) -> np.ndarray:
    """Shoelace area ``(C,)`` of each cell given as concatenated vertex loops."""
    sizes = np.diff(cell_offsets)
    nxt = np.arange(1, len(cell_vertices) + 1)
    nxt[cell_offsets[1:] - 1] = cell_offsets[:-1]
    a, b = vertices[cell_vertices], vertices[cell_vertices[nxt]]
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return 0.5 * np.bincount(np.repeat(np.arange(len(sizes)), sizes), weights=cross, minlength=len(sizes))


def mesh_from_cells(vertices: np.ndarray, cells: list[np.ndarray] | np.ndarray, **kwargs) -> Mesh:
    """Build a :class:`Mesh` from a list of vertex loops, orienting each counter-clockwise."""
    cells = [np.asarray(c, dtype=np.int64) for c in cells]
    sizes = np.array([len(c) for c in cells])
    flat = np.concatenate(cells)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    vertices = np.asarray(vertices, dtype=float)
    flip = signed_cell_areas(vertices, flat, offsets) < 0
    if flip.any():
        cells = [c[::-1] if f else c for c, f in zip(cells, flip)]
        flat = np.concatenate(cells)
    return Mesh(vertices, flat, offsets, **kwargs)

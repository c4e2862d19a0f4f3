"""The one-cell-thick extrusion of a 2D mesh as an OpenFOAM polyMesh.

Faces follow OpenFOAM's conventions: internal faces first, in upper-triangular
order (sorted by owner, then neighbour), each with its normal pointing from
owner to neighbour; then the boundary patches ``airfoil`` (wall),
``farfield`` (patch) and ``frontAndBack`` (empty).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aero_opt.errors import MeshError
from aero_opt.mesh.model import Mesh

DEFAULT_SPAN = 1.0


@dataclass(frozen=True, eq=False)
class Patch:
    name: str
    type: str
    start: int
    size: int


@dataclass(frozen=True, eq=False)
class PolyMesh:
    """OpenFOAM face-based mesh.

    Attributes:
        points: ``(2N, 3)``; point ``i`` and ``i + N`` are vertex ``i`` at z = 0 and z = span.
        face_points: ``(K,)`` concatenated face vertex loops.
        face_offsets: ``(F + 1,)``.
        owner: ``(F,)`` owner cell of each face.
        neighbour: ``(F_internal,)`` neighbour cell of each internal face.
        patches: boundary patches in face order.
    """

    points: np.ndarray
    face_points: np.ndarray
    face_offsets: np.ndarray
    owner: np.ndarray
    neighbour: np.ndarray
    patches: tuple[Patch, ...]
    n_cells: int

    @property
    def n_faces(self) -> int:
        return int(len(self.face_offsets) - 1)

    @property
    def n_internal_faces(self) -> int:
        return int(len(self.neighbour))

    def faces(self) -> list[np.ndarray]:
        return np.split(self.face_points, self.face_offsets[1:-1])

    def side_faces(self, patch: str) -> tuple[np.ndarray, np.ndarray]:
        """Quad faces ``(n, 4)`` of an extruded-edge patch (``airfoil``, ``farfield``) and their owner cells ``(n,)``.

        Points 0 and 1 of each face are the 2D edge, oriented as in its owner cell.
        """
        p = next((q for q in self.patches if q.name == patch), None)
        if p is None or p.type == "empty":
            raise MeshError(f"no side patch '{patch}'; choose one of: airfoil, farfield")
        faces = self.face_points[4 * p.start : 4 * (p.start + p.size)].reshape(-1, 4)  # side faces are quads
        return faces, self.owner[p.start : p.start + p.size]


def extrude(mesh: Mesh, span: float = DEFAULT_SPAN) -> PolyMesh:
    """Extrude ``mesh`` one cell thick in z.

    Raises:
        MeshError: if a boundary edge is neither on the surface loop nor free.
    """
    n = mesh.n_vertices
    pts = np.zeros((2 * n, 3))
    pts[:n, :2] = mesh.vertices
    pts[n:, :2] = mesh.vertices
    pts[n:, 2] = span

    he, cell_of = mesh.half_edges
    key = np.sort(he, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    ks = key[order]
    same_next = np.all(ks[1:] == ks[:-1], axis=1)
    first = np.concatenate([[True], ~same_next])
    group = np.cumsum(first) - 1
    counts = np.bincount(group)
    if counts.max() > 2:
        raise MeshError(f"{mesh.name}: an edge is shared by more than two cells")

    # Internal faces: the half-edge of the lower-numbered cell defines the face.
    pair_start = np.flatnonzero(first)[counts == 2]
    ia, ib = order[pair_start], order[pair_start + 1]
    ca, cb = cell_of[ia], cell_of[ib]
    own_he = np.where(ca < cb, ia, ib)
    own = np.minimum(ca, cb)
    nei = np.maximum(ca, cb)
    if np.any(own == nei):
        raise MeshError(f"{mesh.name}: a cell contains the same edge twice")
    srt = np.lexsort((nei, own))
    own, nei, own_he = own[srt], nei[srt], own_he[srt]

    # Boundary faces, split into wall (surface loop) and farfield.
    single = order[np.flatnonzero(first)[counts == 1]]
    surf_keys = {tuple(sorted(e)) for e in mesh.surface_edges.tolist()}
    is_wall = np.array([tuple(key[i]) in surf_keys for i in single], dtype=bool)
    wall_he, far_he = single[is_wall], single[~is_wall]
    if len(wall_he) != len(mesh.surface):
        raise MeshError(
            f"{mesh.name}: {len(mesh.surface)} surface-loop edges but {len(wall_he)} of them are on the mesh boundary"
        )
    wall_he = wall_he[np.argsort(cell_of[wall_he], kind="stable")]
    far_he = far_he[np.argsort(cell_of[far_he], kind="stable")]

    side = np.concatenate([own_he, wall_he, far_he])
    a, b = he[side, 0], he[side, 1]
    side_faces = np.column_stack([a, b, b + n, a + n]).ravel()
    side_owner = np.concatenate([own, cell_of[wall_he], cell_of[far_he]])

    # frontAndBack: z = 0 face reversed (normal -z), z = span face as is (+z).
    cv, co = mesh.cell_vertices, mesh.cell_offsets
    sizes = np.diff(co)
    pos_cell = np.repeat(np.arange(mesh.n_cells), sizes)
    rev = cv[co[pos_cell] + co[pos_cell + 1] - 1 - np.arange(len(cv))]
    cap_points = np.concatenate([rev, cv + n])
    cap_sizes = np.concatenate([sizes, sizes])
    cap_owner = np.concatenate([np.arange(mesh.n_cells), np.arange(mesh.n_cells)])

    face_points = np.concatenate([side_faces, cap_points])
    face_sizes = np.concatenate([np.full(len(side), 4), cap_sizes])
    offsets = np.concatenate([[0], np.cumsum(face_sizes)])
    owner = np.concatenate([side_owner, cap_owner])
    n_int = len(own)
    patches = (
        Patch("airfoil", "wall", n_int, len(wall_he)),
        Patch("farfield", "patch", n_int + len(wall_he), len(far_he)),
        Patch("frontAndBack", "empty", n_int + len(wall_he) + len(far_he), 2 * mesh.n_cells),
    )
    return PolyMesh(pts, face_points.astype(np.int64), offsets.astype(np.int64), owner.astype(np.int64),
                    nei.astype(np.int64), patches, mesh.n_cells)  # fmt: skip

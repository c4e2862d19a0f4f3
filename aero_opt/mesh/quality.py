"""Mesh-quality metrics of the paper's Table 1, computed as OpenFOAM's checkMesh does.

All geometry follows OpenFOAM v1912 (``primitiveMeshFaceCentresAndAreas``,
``primitiveMeshCellCentresAndVols``, ``primitiveMeshTools``, ``polyMeshCheck``)
on the one-cell-thick extrusion of the 2D mesh:

- E1 cells with volume < VSMALL; E2 face pyramids with volume < -SMALL
  (owner and neighbour pyramids counted separately, as checkMesh reports them);
- E3 faces with skewness > 4; E4 faces whose non-orthogonality cosine <= SMALL;
- Q1 max skewness (all faces); Q2 max and Q3 "average" non-orthogonality in
  degrees (Q3 is acos of the mean cosine over internal faces, as checkMesh
  prints it); Q4 faces with non-orthogonality above 70 degrees that are not
  errors.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from aero_opt.mesh.model import Mesh
from aero_opt.mesh.polymesh import PolyMesh, extrude

VSMALL = 1e-300
ROOTVSMALL = 1e-150
SMALL = 1e-15
SKEW_THRESHOLD = 4.0
NON_ORTH_THRESHOLD_DEG = 70.0
ASPECT_THRESHOLD = 1000.0


@dataclass(frozen=True)
class MeshQuality:
    """The eight metrics of Table 1 plus checkMesh's aspect ratio and volume range."""

    E1: int  # negative-volume cells
    E2: int  # incorrectly oriented faces (negative face pyramids)
    E3: int  # highly skewed faces (skewness > 4)
    E4: int  # non-orthogonality errors (>= 90 degrees)
    Q1: float  # max skewness
    Q2: float  # max non-orthogonality (degrees)
    Q3: float  # average non-orthogonality (degrees)
    Q4: int  # severely non-orthogonal faces (> 70 degrees)
    max_aspect_ratio: float
    min_volume: float
    max_volume: float
    n_cells: int
    n_faces: int

    @property
    def ok(self) -> bool:
        """No Table 1 error and aspect ratio within checkMesh's limit."""
        return self.E1 == 0 and self.E2 == 0 and self.E3 == 0 and self.E4 == 0 and self.max_aspect_ratio <= ASPECT_THRESHOLD

    def to_dict(self) -> dict:
        d = asdict(self)
        d["ok"] = self.ok
        return d


def _faces_padded(poly: PolyMesh) -> tuple[np.ndarray, np.ndarray]:
    """Faces as a padded index array ``(F, K)`` (padding repeats the last point) and sizes ``(F,)``."""
    sizes = np.diff(poly.face_offsets)
    k = int(sizes.max())
    j = np.minimum(np.arange(k)[None, :], sizes[:, None] - 1)
    return poly.face_points[poly.face_offsets[:-1, None] + j], sizes


def face_centres_and_areas(poly: PolyMesh) -> tuple[np.ndarray, np.ndarray]:
    """OpenFOAM face centres ``(F, 3)`` and area vectors ``(F, 3)``.

    Triangles directly; larger faces by the fan of triangles about the point
    average, weighting triangle centroids by the triangle area magnitudes.
    """
    idx, sizes = _faces_padded(poly)
    p = poly.points[idx]  # (F, K, 3)
    k = idx.shape[1]
    valid = np.arange(k)[None, :] < sizes[:, None]
    avg = (p * valid[..., None]).sum(axis=1) / sizes[:, None]
    nxt_j = (np.arange(k)[None, :] + 1) % sizes[:, None]
    p_next = np.take_along_axis(p, np.broadcast_to(nxt_j[..., None], p.shape), axis=1)
    n = np.cross(p_next - p, avg[:, None, :] - p) * valid[..., None]
    a = np.linalg.norm(n, axis=2)
    c = p + p_next + avg[:, None, :]
    sum_n = n.sum(axis=1)
    sum_a = a.sum(axis=1)
    sum_ac = (a[..., None] * c).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        ctr = np.where(sum_a[:, None] < ROOTVSMALL, avg, sum_ac / (3.0 * sum_a[:, None]))
    area = np.where(sum_a[:, None] < ROOTVSMALL, 0.0, 0.5 * sum_n)
    tri = sizes == 3
    if tri.any():
        pt = p[tri, :3]
        ctr[tri] = pt.sum(axis=1) / 3.0
        area[tri] = 0.5 * np.cross(pt[:, 1] - pt[:, 0], pt[:, 2] - pt[:, 0])
    return ctr, area


def cell_centres_and_volumes(poly: PolyMesh, fctr: np.ndarray, farea: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """OpenFOAM cell centres ``(C, 3)`` and volumes ``(C,)`` by face-pyramid decomposition."""
    nc = poly.n_cells
    own, nei = poly.owner, poly.neighbour
    ni = len(nei)

    def acc(values: np.ndarray, cells: np.ndarray) -> np.ndarray:
        if values.ndim == 1:
            return np.bincount(cells, weights=values, minlength=nc)
        return np.stack([np.bincount(cells, weights=values[:, d], minlength=nc) for d in range(values.shape[1])], axis=1)

    n_faces = np.bincount(own, minlength=nc) + np.bincount(nei, minlength=nc)
    c_est = (acc(fctr, own) + acc(fctr[:ni], nei)) / n_faces[:, None]
    pyr_own = np.einsum("ij,ij->i", farea, fctr - c_est[own])
    pc_own = 0.75 * fctr + 0.25 * c_est[own]
    pyr_nei = np.einsum("ij,ij->i", farea[:ni], c_est[nei] - fctr[:ni])
    pc_nei = 0.75 * fctr[:ni] + 0.25 * c_est[nei]
    vol3 = acc(pyr_own, own) + acc(pyr_nei, nei)
    ctr_sum = acc(pyr_own[:, None] * pc_own, own) + acc(pyr_nei[:, None] * pc_nei, nei)
    with np.errstate(invalid="ignore", divide="ignore"):
        ctr = np.where(np.abs(vol3)[:, None] > VSMALL, ctr_sum / vol3[:, None], c_est)
    return ctr, vol3 / 3.0


def face_orthogonality(poly: PolyMesh, farea: np.ndarray, cctr: np.ndarray) -> np.ndarray:
    """Cosine between owner-neighbour vector and face normal, internal faces ``(F_internal,)``."""
    ni = poly.n_internal_faces
    d = cctr[poly.neighbour] - cctr[poly.owner[:ni]]
    s = farea[:ni]
    return np.einsum("ij,ij->i", d, s) / (np.linalg.norm(d, axis=1) * np.linalg.norm(s, axis=1) + ROOTVSMALL)


def face_skewness(poly: PolyMesh, fctr: np.ndarray, farea: np.ndarray, cctr: np.ndarray) -> np.ndarray:
    """OpenFOAM face skewness of every face ``(F,)`` (boundary faces mirrored)."""
    ni = poly.n_internal_faces
    own = poly.owner
    cpf = fctr - cctr[own]
    d = np.empty_like(cpf)
    d[:ni] = cctr[poly.neighbour] - cctr[own[:ni]]
    normal = farea[ni:] / (np.linalg.norm(farea[ni:], axis=1, keepdims=True) + ROOTVSMALL)
    d[ni:] = normal * np.einsum("ij,ij->i", normal, cpf[ni:])[:, None]
    sv = cpf - (np.einsum("ij,ij->i", farea, cpf) / (np.einsum("ij,ij->i", farea, d) + ROOTVSMALL))[:, None] * d
    mag_sv = np.linalg.norm(sv, axis=1)
    sv_hat = sv / (mag_sv[:, None] + ROOTVSMALL)
    fd = np.linalg.norm(d, axis=1)
    fd[:ni] *= 0.2
    fd[ni:] *= 0.4
    fd += ROOTVSMALL
    idx, sizes = _faces_padded(poly)
    proj = np.abs(np.einsum("ikj,ij->ik", poly.points[idx] - fctr[:, None, :], sv_hat))
    fd = np.maximum(fd, proj.max(axis=1))
    return mag_sv / fd


def pyramid_volumes(
    poly: PolyMesh, fctr: np.ndarray, farea: np.ndarray, cctr: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Owner ``(F,)`` and neighbour ``(F_internal,)`` face-pyramid volumes (positive when valid)."""
    ni = poly.n_internal_faces
    own_v = np.einsum("ij,ij->i", farea, fctr - cctr[poly.owner]) / 3.0
    nei_v = np.einsum("ij,ij->i", farea[:ni], cctr[poly.neighbour] - fctr[:ni]) / 3.0
    return own_v, nei_v


def aspect_ratio(poly: PolyMesh, farea: np.ndarray) -> np.ndarray:
    """checkMesh's 2D aspect ratio per cell ``(C,)`` (x and y directions only)."""
    nc = poly.n_cells
    ni = poly.n_internal_faces
    mag = np.abs(farea[:, :2])
    s = np.stack(
        [np.bincount(poly.owner, mag[:, d], nc) + np.bincount(poly.neighbour, mag[:ni, d], nc) for d in range(2)], axis=1
    )
    return s.max(axis=1) / (s.min(axis=1) + ROOTVSMALL)


def mesh_quality(mesh: Mesh | PolyMesh) -> MeshQuality:
    """Compute the Table 1 metrics of a 2D mesh (or an extruded :class:`PolyMesh`)."""
    poly = extrude(mesh) if isinstance(mesh, Mesh) else mesh
    fctr, farea = face_centres_and_areas(poly)
    cctr, vol = cell_centres_and_volumes(poly, fctr, farea)
    ortho = face_orthogonality(poly, farea, cctr)
    skew = face_skewness(poly, fctr, farea, cctr)
    ni = poly.n_internal_faces
    own_v, nei_v = pyramid_volumes(poly, fctr, farea, cctr)
    severe_cos = np.cos(np.deg2rad(NON_ORTH_THRESHOLD_DEG))
    below = ortho < severe_cos
    deg = lambda c: float(np.rad2deg(np.arccos(np.clip(c, -1.0, 1.0))))  # noqa: E731
    return MeshQuality(
        E1=int(np.sum(vol < VSMALL)),
        E2=int(np.sum(own_v < -SMALL) + np.sum(nei_v < -SMALL)),
        E3=int(np.sum(skew > SKEW_THRESHOLD)),
        E4=int(np.sum(below & (ortho <= SMALL))),
        Q1=float(skew.max()),
        Q2=deg(ortho.min()) if ni else 0.0,
        Q3=deg(ortho.mean()) if ni else 0.0,
        Q4=int(np.sum(below & (ortho > SMALL))),
        max_aspect_ratio=float(aspect_ratio(poly, farea).max()),
        min_volume=float(vol.min()),
        max_volume=float(vol.max()),
        n_cells=poly.n_cells,
        n_faces=poly.n_faces,
    )

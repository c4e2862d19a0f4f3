"""Readers for Selig/Lednicer ``.dat`` files and unordered point clouds.

Every parse error names the file and the 1-based line.
"""

from __future__ import annotations

import math
import re
import warnings
from pathlib import Path

import numpy as np

from aero_opt.airfoils.airfoil import Airfoil
from aero_opt.airfoils.validation import check_outline, check_points
from aero_opt.errors import AeroOptWarning, GeometryError

_SPLIT = re.compile(r"[,\s;]+")


def _numbers(text: str) -> list[float] | None:
    parts = [p for p in _SPLIT.split(text.strip()) if p]
    try:
        return [float(p) for p in parts]
    except ValueError:
        return None


def _read_lines(path: Path) -> list[str]:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise GeometryError(f"{path}: no such file") from None
    except OSError as exc:
        raise GeometryError(f"{path}: cannot read ({exc.strerror})") from None
    try:
        return raw.decode("utf-8").splitlines()
    except UnicodeDecodeError:
        try:
            return raw.decode("latin-1").splitlines()
        except UnicodeDecodeError:  # pragma: no cover - latin-1 decodes any byte
            raise GeometryError(f"{path}: not a text file") from None


def _pair(path: Path, lineno: int, line: str) -> tuple[float, float]:
    nums = _numbers(line)
    if nums is None:
        raise GeometryError(f"{path}:{lineno}: expected two numbers 'x y' (got {line.strip()!r})")
    if len(nums) != 2:
        raise GeometryError(f"{path}:{lineno}: expected two columns 'x y' (got {len(nums)}: {line.strip()!r})")
    if not all(math.isfinite(v) for v in nums):
        raise GeometryError(f"{path}:{lineno}: coordinate is not finite ({line.strip()!r})")
    return nums[0], nums[1]


def read_dat(path: str | Path) -> Airfoil:
    """Read a Selig- or Lednicer-format airfoil file.

    Selig: a name line, then ``x y`` pairs from the trailing edge over the upper
    surface to the leading edge and back along the lower surface. Lednicer: a
    name line, a line ``NU NL`` with the point counts, then the upper and the
    lower surface, each from leading to trailing edge.

    Text after the coordinate block (a URL, a credit, a note such as ``(15%)``, as files from the UIUC
    database often carry) is ignored with an :class:`AeroOptWarning` naming its first line; a line that
    is not a coordinate pair inside the block is an error naming file and line.

    Returns:
        The outline in Selig order (not normalised).
    """
    path = Path(path)
    lines = _read_lines(path)
    body = [(i + 1, ln) for i, ln in enumerate(lines) if ln.strip() and not ln.lstrip().startswith("#")]
    body = _drop_trailing_text(path, body)
    if not body:
        raise GeometryError(f"{path}: file is empty")
    name = path.stem
    first_nums = _numbers(body[0][1])
    if first_nums is None or len(first_nums) != 2:
        name = body[0][1].strip() or name
        body = body[1:]
    if not body:
        raise GeometryError(f"{path}: no coordinates after the name line")
    lineno, line = body[0]
    x0, y0 = _pair(path, lineno, line)
    if x0 > 1.5 and y0 > 1.5 and float(x0).is_integer() and float(y0).is_integer():
        coords, line_of = _lednicer(path, body[1:], int(x0), int(y0), lineno)
    else:
        coords = np.array([_pair(path, ln_no, ln) for ln_no, ln in body])
        line_of = np.array([ln_no for ln_no, _ in body])
    check_points(coords, source=str(path))
    _check_crossing(path, coords, line_of)
    return Airfoil(name=name, coords=coords)


def _is_pair(line: str) -> bool:
    nums = _numbers(line)
    return nums is not None and len(nums) == 2


def _drop_trailing_text(path: Path, body: list[tuple[int, str]]) -> list[tuple[int, str]]:
    """``body`` up to its last coordinate pair; what follows is text, ignored with a warning."""
    last = max((k for k, (_, ln) in enumerate(body) if _is_pair(ln)), default=-1)
    if last < 1 or last == len(body) - 1:
        return body
    lineno, line = body[last + 1]
    n = len(body) - last - 1
    warnings.warn(f"{path}:{lineno}: ignored {n} line{'s' if n > 1 else ''} of text after the coordinates "
                  f"(from {line.strip()!r})", AeroOptWarning, stacklevel=3)  # fmt: skip
    return body[: last + 1]


def _check_crossing(path: Path, coords: np.ndarray, line_of: np.ndarray) -> None:
    closed = np.allclose(coords[0], coords[-1], rtol=0, atol=1e-12)
    n = len(coords) - 1 if closed else len(coords)
    check_outline(coords[:n], source=str(path), line_of=line_of[:n])


def _lednicer(
    path: Path, body: list[tuple[int, str]], n_upper: int, n_lower: int, count_line: int
) -> tuple[np.ndarray, np.ndarray]:
    if len(body) != n_upper + n_lower:
        raise GeometryError(
            f"{path}:{count_line}: Lednicer header announces {n_upper} + {n_lower} points "
            f"but {len(body)} coordinate lines follow"
        )
    pts = np.array([_pair(path, ln_no, ln) for ln_no, ln in body])
    lines = np.array([ln_no for ln_no, _ in body])
    order = np.concatenate([np.arange(n_upper)[::-1], n_upper + np.arange(n_lower)])
    if np.allclose(pts[n_upper], pts[0]):  # shared leading-edge point
        order = np.delete(order, n_upper)
    return pts[order], lines[order]


def read_point_cloud(path: str | Path) -> np.ndarray:
    """Read an unordered ``.xyz``/``.csv`` point cloud with two columns ``x y``.

    Lines starting with ``#`` are comments; a first line of column names
    (``x,y``) is allowed.

    Returns:
        ``(n, 2)`` array, order as in the file (carries no topology).
    """
    path = Path(path)
    lines = _read_lines(path)
    pts = []
    for i, ln in enumerate(lines, start=1):
        text = ln.strip()
        if not text or text.startswith("#"):
            continue
        if not pts and _numbers(text) is None and re.fullmatch(r"[A-Za-z_]+[,\s;]+[A-Za-z_]+", text):
            continue  # header such as "x,y"
        pts.append(_pair(path, i, ln))
    coords = np.array(pts, dtype=float).reshape(-1, 2)
    check_points(coords, source=str(path))
    return coords

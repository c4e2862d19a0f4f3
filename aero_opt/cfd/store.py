"""The one crash-safe SQLite store of CFD runs, one row per key: the surrogate's dataset, a study's kept
verification runs and a ``cfd-batch`` all write it.

A sample is what one CFD run gives: for a decoded mesh the surface vertices in decoded-mesh order, the
surface pressure there and the latent code; for any run Cd and Cl, the flow conditions and convergence
info, the spec, the solver build and wall time, and the whole :class:`~aero_opt.cfd.result.CFDResult`.
Failed runs are stored too (status ``failed`` with the reason), never dropped. A store written by the
former ``ResultStore`` (a ``results`` table) gains its runs as samples when opened for writing.
"""

from __future__ import annotations

import json
import sqlite3
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aero_opt.cfd.result import CFDResult
from aero_opt.errors import ConfigError

_SCHEMA = """
CREATE TABLE IF NOT EXISTS samples (
    key TEXT PRIMARY KEY,
    spec TEXT NOT NULL,
    source TEXT NOT NULL,
    status TEXT NOT NULL,
    reason TEXT,
    cd REAL, cl REAL,
    iterations INTEGER,
    wall_time REAL,
    openfoam TEXT,
    conditions TEXT NOT NULL,
    template TEXT NOT NULL,
    n_vertices INTEGER,
    surface BLOB, cp BLOB, p BLOB, latent BLOB,
    finished_at REAL NOT NULL,
    result TEXT
)
"""
# An optimisation a study made before its CFD runs, kept so a study resumed on another machine verifies the
# same design (float32 Adam is not bit-reproducible across machines, and near-equal starts flip).
_DESIGNS = """
CREATE TABLE IF NOT EXISTS designs (
    name TEXT PRIMARY KEY,
    record TEXT NOT NULL,
    finished_at REAL NOT NULL
)
"""
_COLUMNS = ("key", "spec", "source", "status", "reason", "cd", "cl", "iterations", "wall_time", "openfoam", "conditions",
            "template", "n_vertices", "surface", "cp", "p", "latent", "finished_at", "result")  # fmt: skip


def _blob(a: np.ndarray | None) -> bytes | None:
    return None if a is None or len(a) == 0 else np.ascontiguousarray(a, dtype="<f8").tobytes()


def latent_hash(z: np.ndarray, n: int = 10) -> str:
    """The first ``n`` hex digits of the sha1 of the latent code ``z`` (as float64): names a decoded shape.

    Shapes:
        z: ``(d,)``.
    """
    import hashlib

    return hashlib.sha1(np.ascontiguousarray(np.asarray(z, dtype=np.float64)).tobytes()).hexdigest()[:n]


#: Two surfaces closer than this everywhere (chords) are the same CFD case.
SAME_SURFACE_TOL = 1e-7


def _same_surface(stored: np.ndarray, surface: np.ndarray) -> np.ndarray:
    """Which of the stored surfaces ``(n, S, 2)`` equal ``surface`` ``(S, 2)`` to :data:`SAME_SURFACE_TOL`."""
    if stored.shape[1:] != surface.shape:
        return np.zeros(len(stored), bool)
    return np.max(np.abs(stored - surface[None]), axis=(1, 2)) <= SAME_SURFACE_TOL


def _array(b: bytes | None, cols: int | None = None) -> np.ndarray:
    if b is None:
        return np.zeros((0, cols) if cols else 0)
    a = np.frombuffer(b, dtype="<f8").copy()
    return a.reshape(-1, cols) if cols else a


@dataclass
class Sample:
    """One CFD sample.

    Shapes:
        surface: ``(S, 2)`` decoded surface vertices; cp, p: ``(S,)``; latent: ``(d,)``.
    """

    key: str
    spec: str
    source: str
    status: str
    conditions: dict
    template: str
    reason: str = ""
    cd: float = float("nan")
    cl: float = float("nan")
    iterations: int = 0
    wall_time: float = 0.0
    openfoam: str = ""
    surface: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    cp: np.ndarray = field(default_factory=lambda: np.zeros(0))
    p: np.ndarray = field(default_factory=lambda: np.zeros(0))
    latent: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def converged(self) -> bool:
        return self.status == "converged"


def _sample_of(key: str, r: CFDResult, spec: str = "", source: str = "cfd-batch", template: str = "") -> Sample:
    return Sample(key=key, spec=spec or key, source=source, status=r.status.value, conditions=dict(r.conditions),
                  template=template, reason=r.reason, cd=r.cd, cl=r.cl, iterations=r.iterations, wall_time=r.wall_time,
                  openfoam=r.openfoam, cp=np.asarray(r.cp, dtype=float), p=np.asarray(r.p_surface, dtype=float))  # fmt: skip


class SampleStore:
    """Each sample is committed at once (WAL, synchronous FULL): ``kill -9`` loses only running cases."""

    def __init__(self, path: str | Path, readonly: bool = False) -> None:
        self.path = Path(path)
        if readonly and not self.path.is_file():
            raise ConfigError(f"{self.path}: no such CFD dataset")
        if not readonly:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            uri = f"file:{self.path}?mode=ro" if readonly else str(self.path)
            self._db = sqlite3.connect(uri, timeout=30.0, uri=readonly)
            if not readonly:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=FULL")
                self._db.execute(_SCHEMA)
                self._db.execute(_DESIGNS)
                self._migrate()
                self._db.commit()
            self._db.execute("SELECT count(*) FROM samples").fetchone()
        except sqlite3.DatabaseError as exc:
            raise ConfigError(f"{self.path}: not a usable CFD dataset ({exc})") from None

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> SampleStore:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _migrate(self) -> None:
        """Bring an older file up to the current layout without losing a row: the ``result`` column, and the
        runs of a former ``ResultStore`` ``results`` table (kept as it is) copied in as samples."""
        cols = {r[1] for r in self._db.execute("PRAGMA table_info(samples)")}
        if "result" not in cols:
            self._db.execute("ALTER TABLE samples ADD COLUMN result TEXT")
        old = self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table' AND name = 'results'").fetchone()
        if old:
            have = self.keys()
            for key, finished, text in self._db.execute("SELECT key, finished_at, result_json FROM results").fetchall():
                if key not in have:
                    self._insert(_sample_of(key, CFDResult.from_json(text)), text, finished)

    def keys(self) -> set[str]:
        return {r[0] for r in self._db.execute("SELECT key FROM samples")}

    def finished_keys(self) -> list[str]:
        """Every sample's key in the order the samples finished."""
        return [r[0] for r in self._db.execute("SELECT key FROM samples ORDER BY finished_at, key")]

    def _insert(self, s: Sample, result: str | None, finished: float) -> None:
        self._db.execute(
            f"INSERT OR REPLACE INTO samples ({', '.join(_COLUMNS)}) VALUES ({', '.join('?' * len(_COLUMNS))})",
            (s.key, s.spec, s.source, s.status, s.reason, s.cd, s.cl, s.iterations, s.wall_time, s.openfoam,
             json.dumps(s.conditions, sort_keys=True), s.template, len(s.surface), _blob(s.surface), _blob(s.cp),
             _blob(s.p), _blob(s.latent), finished, result),
        )  # fmt: skip

    def put(self, s: Sample, result: CFDResult | None = None) -> None:
        """Store (or replace) the sample, with the whole CFD result it came from when given."""
        with self._db:
            self._insert(s, result.to_json() if result is not None else None, time.time())

    def put_result(self, key: str, result: CFDResult, spec: str = "", source: str = "cfd-batch",
                   template: str = "") -> None:  # fmt: skip
        """Store a CFD run of any mesh (``cfd-batch``) under ``key``; :meth:`result` gives it back whole."""
        self.put(_sample_of(key, result, spec, source, template), result)

    def result(self, key: str) -> CFDResult | None:
        """The whole CFD result stored under ``key`` (``None`` when there is no such key, or the sample was
        stored without one)."""
        try:
            row = self._db.execute("SELECT result FROM samples WHERE key = ?", (key,)).fetchone()
        except sqlite3.OperationalError:  # a file of the older layout, opened read-only: no whole results in it
            return None
        return CFDResult.from_json(row[0]) if row and row[0] else None

    def put_design(self, name: str, record: dict) -> None:
        """Keep a study's optimisation (a JSON-able record) under ``name``, replacing an older one."""
        with self._db:
            self._db.execute("INSERT OR REPLACE INTO designs (name, record, finished_at) VALUES (?, ?, ?)",
                             (name, json.dumps(record), time.time()))  # fmt: skip

    def design(self, name: str) -> dict | None:
        """The optimisation record kept under ``name``; ``None`` when there is none (or the file predates them)."""
        try:
            row = self._db.execute("SELECT record FROM designs WHERE name = ?", (name,)).fetchone()
        except sqlite3.OperationalError:  # an older file opened read-only: no designs table
            return None
        return json.loads(row[0]) if row else None

    def templates(self) -> list[str]:
        """The CFD templates the stored runs were made on, sorted."""
        return sorted(r[0] for r in self._db.execute("SELECT DISTINCT template FROM samples"))

    def samples(self, status: str | None = "converged", source: str | None = None, order: str = "key",
                key: str | None = None) -> list[Sample]:  # fmt: skip
        """Samples ordered by ``key`` or by ``finished`` time, optionally only one status, source and/or key."""
        q = "SELECT key, spec, source, status, reason, cd, cl, iterations, wall_time, openfoam, conditions, template, " \
            "surface, cp, p, latent FROM samples"  # fmt: skip
        where, args = [], []
        if status is not None:
            where.append("status = ?")
            args.append(status)
        if source is not None:
            where.append("source = ?")
            args.append(source)
        if key is not None:
            where.append("key = ?")
            args.append(key)
        if where:
            q += " WHERE " + " AND ".join(where)
        out = []
        if order not in ("key", "finished"):
            raise ConfigError(f"unknown sample order '{order}'; choose one of: key, finished")
        by = "finished_at, key" if order == "finished" else "key"
        for r in self._db.execute(q + f" ORDER BY {by}", args):
            out.append(Sample(key=r[0], spec=r[1], source=r[2], status=r[3], reason=r[4] or "", cd=r[5], cl=r[6],
                              iterations=r[7], wall_time=r[8], openfoam=r[9] or "", conditions=json.loads(r[10]),
                              template=r[11], surface=_array(r[12], 2), cp=_array(r[13]), p=_array(r[14]),
                              latent=_array(r[15])))  # fmt: skip
        return out

    def merge_from(self, other: str | Path, source_prefix: str = "") -> int:
        """Copy the samples of another store whose key is not here yet (e.g. an SBO loop's new samples);
        only sources starting with ``source_prefix``. Returns how many were added."""
        with SampleStore(other, readonly=True) as src:
            return self.add_new(src.samples(status=None, order="finished"), source_prefix)

    def _surfaces(self, conditions: str, template: str) -> tuple[list[str], np.ndarray]:
        """Keys and surfaces ``(n, S, 2)`` of the stored samples of one template and flow condition whose
        surfaces have the most common size, latest first."""
        rows = self._db.execute("SELECT key, surface FROM samples WHERE template = ? AND conditions = ? AND surface IS "
                                "NOT NULL ORDER BY finished_at DESC", (template, conditions)).fetchall()  # fmt: skip
        rows = [(k, _array(b, 2)) for k, b in rows]
        if not rows:
            return [], np.zeros((0, 0, 2))
        sizes = [len(a) for _, a in rows]
        n = max(set(sizes), key=sizes.count)
        rows = [(k, a) for k, a in rows if len(a) == n]
        return [k for k, _ in rows], np.stack([a for _, a in rows])

    def find_case(self, surface: np.ndarray, conditions: dict, template: str) -> Sample | None:
        """The stored sample of the same CFD case (the same surface to 1e-7 c, template and conditions),
        latest first; ``None`` when there is none.

        Shapes:
            surface: ``(S, 2)`` in the template's surface order.
        """
        surface = np.asarray(surface, dtype=float)
        keys, stored = self._surfaces(json.dumps(conditions, sort_keys=True), template)
        hit = np.flatnonzero(_same_surface(stored, surface)) if len(keys) else []
        return self.samples(status=None, key=keys[hit[0]])[0] if len(hit) else None

    def add_new(self, samples, source_prefix: str = "") -> int:
        """Store the samples whose source starts with ``source_prefix`` and that are not here yet: neither
        their key nor the same CFD case (surface, template and conditions) under another key, so that
        a shape merged twice under two names cannot sit on both sides of a train/holdout split.
        Returns how many were added."""
        have = self.keys()
        cases: dict[tuple[str, str], np.ndarray] = {}
        added = 0
        for smp in samples:
            if smp.key in have or not smp.source.startswith(source_prefix):
                continue
            surface = np.asarray(smp.surface, dtype=float)
            if surface.size:
                c = (json.dumps(smp.conditions, sort_keys=True), smp.template)
                if c not in cases:
                    cases[c] = self._surfaces(*c)[1]
                if len(cases[c]) and _same_surface(cases[c], surface).any():
                    continue
                if cases[c].shape[1:] in ((0, 2), surface.shape):
                    cases[c] = np.concatenate([cases[c].reshape(-1, *surface.shape), surface[None]])
            self.put(smp)
            have.add(smp.key)
            added += 1
        return added

    def counts(self) -> dict[str, int]:
        return {r[0]: r[1] for r in self._db.execute("SELECT status, count(*) FROM samples GROUP BY status")}

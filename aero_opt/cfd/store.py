"""Crash-safe SQLite store of finished CFD runs, one row per job key."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path

from aero_opt.cfd.result import CFDResult
from aero_opt.errors import CFDError

_SCHEMA = """
CREATE TABLE IF NOT EXISTS results (
    key TEXT PRIMARY KEY,
    status TEXT NOT NULL,
    cd REAL, cl REAL, cm REAL,
    iterations INTEGER,
    wall_time REAL,
    finished_at REAL NOT NULL,
    result_json TEXT NOT NULL
)
"""


class ResultStore:
    """Each finished run is committed at once (WAL journal, synchronous FULL), so a
    ``kill -9`` of the writer loses nothing that was already stored."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            self._db = sqlite3.connect(self.path, timeout=30.0)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=FULL")
            self._db.execute(_SCHEMA)
            self._db.commit()
        except sqlite3.DatabaseError as exc:
            raise CFDError(f"{self.path}: not a usable result database ({exc})") from None

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "ResultStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def keys(self) -> set[str]:
        return {row[0] for row in self._db.execute("SELECT key FROM results")}

    def put(self, key: str, result: CFDResult) -> None:
        with self._db:
            self._db.execute(
                "INSERT OR REPLACE INTO results VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (key, result.status.value, result.cd, result.cl, result.cm, result.iterations, result.wall_time,
                 time.time(), result.to_json()),
            )  # fmt: skip

    def get(self, key: str) -> CFDResult | None:
        row = self._db.execute("SELECT result_json FROM results WHERE key = ?", (key,)).fetchone()
        return CFDResult.from_json(row[0]) if row else None

    def rows(self) -> list[dict]:
        cur = self._db.execute("SELECT key, status, cd, cl, cm, iterations, wall_time FROM results ORDER BY key")
        names = [d[0] for d in cur.description]
        return [dict(zip(names, r)) for r in cur.fetchall()]

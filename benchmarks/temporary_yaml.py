"""A changed copy of a shipped YAML for one benchmark run: ``studies/.bench-*.yaml`` (relative paths in it
still resolve from the repository root), validated before any work and removed afterwards."""

from __future__ import annotations

import contextlib
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


@contextlib.contextmanager
def temporary_yaml(raw: dict, validate: Callable[[Path], object] | None = None) -> Iterator[str]:
    """Write ``raw`` to ``studies/.bench-XXXX.yaml``, check it with ``validate(path)`` (e.g. ``load_study``), and
    yield its path relative to the repository root; the file is removed on exit, also after an error."""
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", dir=ROOT / "studies", prefix=".bench-", delete=False) as fh:
        yaml.safe_dump(raw, fh, sort_keys=False)
    path = Path(fh.name)
    try:
        if validate is not None:
            validate(path)
        yield str(path.relative_to(ROOT))
    finally:
        path.unlink(missing_ok=True)

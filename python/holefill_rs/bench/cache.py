"""The peers' result cache of the accuracy run: a peer's row for a cut-hole case does not
change when holefill does, so ``make bench`` keeps it in a JSON file and measures only the
cases it lacks; holefill's rows are always measured.

A row is found again only for the same case and the same way of measuring it: the key holds
the model, ratio and seed, a digest of the holed mesh (:func:`~holefill_rs.bench.cases.case_key`),
the tool's name, version and settings, the profile's sample counts and time limit, and a
digest of the code that fills and measures (the adapters, the metrics, the accuracy run).
Each entry keeps when and on what machine it was measured, which the report gives. Timeouts
are not kept (they depend on the machine's load): such a case is measured again.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

#: The modules whose code makes a peer's row; a change to any of them empties the cache.
_ROW_MODULES = ("peers", "metrics", "accuracy")
#: Row statuses that are measured again rather than kept.
TRANSIENT = ("timeout", "not run")


def _code_digest() -> str:
    digest = hashlib.sha1()
    for name in _ROW_MODULES:
        digest.update((Path(__file__).parent / f"{name}.py").read_bytes())
    return digest.hexdigest()[:12]


def _plain(value):
    """``value`` as JSON can hold it (numpy scalars and arrays to Python numbers and lists)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not serialisable")


class PeerCache:
    """The rows of one cache file, read once; :meth:`save` writes it back atomically."""

    def __init__(self, path: Optional[Path], machine: str):
        self.path = Path(path) if path is not None else None
        self.machine = machine
        self.code = _code_digest()
        self.entries: Dict[str, dict] = {}
        if self.path is not None and self.path.is_file():
            try:
                self.entries = json.loads(self.path.read_text())
            except (OSError, ValueError):
                self.entries = {}  # an unreadable cache is measured again, never half used
        self.used: List[dict] = []
        self.stored = 0

    def key(self, case_key: str, tool: str, version: str, settings: str, profile) -> str:
        """The key of ``tool``'s row for the case of ``case_key`` under ``profile``."""
        how = f"{settings}|{profile.n_samples}|{profile.emd_samples}|{profile.timeout_s:g}|{self.code}"
        return f"{case_key}|{tool}|{version}|{hashlib.sha1(how.encode()).hexdigest()[:12]}"

    def get(self, key: str) -> Optional[dict]:
        """The cached row (marked with ``cached_at`` and ``cached_on``), ``None`` when absent."""
        entry = self.entries.get(key) if self.path is not None else None
        if entry is None:
            return None
        row = dict(entry["row"], cached_at=entry["measured_at"], cached_on=entry["machine"])
        self.used.append(row)
        return row

    def put(self, key: str, row: dict) -> None:
        """Keeps ``row`` (measured now) unless its status is transient."""
        if self.path is None or row.get("status") in TRANSIENT:
            return
        when = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        self.entries[key] = dict(row=row, measured_at=when, machine=self.machine)
        self.stored += 1

    def save(self) -> None:
        """Writes the file (temporary file, then rename) when something was added."""
        if self.path is None or not self.stored:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=self.path.parent, prefix=self.path.name, suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as fh:
                json.dump(self.entries, fh, default=_plain)
            os.replace(tmp, self.path)
        except BaseException:
            os.unlink(tmp)
            raise
        self.stored = 0

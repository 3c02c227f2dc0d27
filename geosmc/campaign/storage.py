"""A campaign folder: ``campaign.json`` (the manifest: resolved spec, seed, samples, batch size), ``runs/`` (the
Parquet dataset, one file per finished batch, written to a temporary name and renamed: a file is complete or absent),
``batches.jsonl`` (wall time and worker of each batch: the only non-reproducible record, kept out of the rows),
``summary.json`` and ``campaign.html``.

``--resume`` checks that the manifest is the same campaign (spec, seed, samples, batch size) and runs only the
batches whose file is missing: no finished run is lost or repeated.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from ..scenarios.outdir import MARKER, OutputError

MANIFEST = "campaign.json"
RUNS = "runs"


class CampaignFolder:
    """The constructor only checks (nothing is created: a campaign that cannot start leaves no folder);
    :meth:`create` makes ``runs/`` and writes the manifest."""

    def __init__(self, out, manifest: dict, *, resume: bool):
        self.out = Path(out)
        self.runs = self.out / RUNS
        if self.out.exists() and not self.out.is_dir():
            raise OutputError(f"{self.out}: exists and is not a folder")
        has_manifest = (self.out / MANIFEST).is_file()
        if resume:
            if not has_manifest:
                raise OutputError(f"{self.out}: --resume needs a campaign folder ({MANIFEST} not found)")
            old = json.loads((self.out / MANIFEST).read_text())
            for k in ("spec", "seed", "samples", "batch_size", "controllers"):
                if old.get(k) != manifest.get(k):
                    raise OutputError(f"{self.out}: --resume of a different campaign ({k} differs: folder has "
                                      f"{_short(old.get(k))}, this run {_short(manifest.get(k))})")
        elif self.out.is_dir() and any(self.out.iterdir()):
            if has_manifest:
                raise OutputError(f"{self.out}: holds a campaign already; add --resume to finish it, or choose "
                                  f"another --out")
            raise OutputError(f"{self.out}: exists, is not empty and is not a campaign folder; choose another --out")
        parent = self.out.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not os.access(self.out if self.out.is_dir() else parent, os.W_OK | os.X_OK):
            raise OutputError(f"{self.out}: cannot write there (permission denied)")
        self.manifest = manifest
        self.resume = resume

    def create(self, files: dict | None = None) -> None:
        """Make the folder: ``runs/``, the manifest (not on resume) and ``files`` {name: text}."""
        try:
            self.runs.mkdir(parents=True, exist_ok=True)
            if not self.resume:
                write_atomic(self.out / MANIFEST, json.dumps(self.manifest, indent=2))
                (self.out / MARKER).write_text("written by geosmc\n")
                for name, text in (files or {}).items():
                    write_atomic(self.out / name, text)
        except OSError as exc:
            raise OutputError(f"{self.out}: cannot write there ({exc.strerror or exc})") from None

    def batch_path(self, b: int) -> Path:
        return self.runs / f"part-{b:06d}.parquet"

    def done(self, b: int) -> bool:
        return self.batch_path(b).is_file()

    def write_batch(self, b: int, rows: list, info: dict) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist(sorted(rows, key=lambda r: r["sample"]))
        fd, tmp = tempfile.mkstemp(prefix=f".part-{b:06d}.", suffix=".tmp", dir=self.runs)
        os.close(fd)
        try:
            pq.write_table(table, tmp)
            os.replace(tmp, self.batch_path(b))
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        with open(self.out / "batches.jsonl", "a") as f:
            f.write(json.dumps({"batch": b, **info}) + "\n")


def write_atomic(path: Path, text: str) -> None:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def read_runs(out) -> dict:
    """The rows of a campaign folder as columns, sorted by sample index.

    Parameters
    ----------
    out : str or Path
        The campaign's output folder (its Parquet batches).

    Returns
    -------
    dict
        Column name -> numpy array.
    """
    import pyarrow.parquet as pq

    runs = Path(out) / RUNS
    files = sorted(runs.glob("part-*.parquet"))
    if not files:
        return {}
    import pyarrow as pa

    table = pa.concat_tables([pq.read_table(f) for f in files])
    cols = {n: table.column(n).to_numpy(zero_copy_only=False) for n in table.column_names}
    order = np.argsort(cols["sample"], kind="stable")
    return {n: v[order] for n, v in cols.items()}


def _short(v) -> str:
    s = json.dumps(v)
    return s if len(s) < 80 else s[:77] + "..."

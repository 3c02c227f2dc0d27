"""The optional dependencies ("extras") of geosmc, and the one-line message a command gives when one is missing.

The core install (``pip install geosmc``) runs ``simulate``, ``spec``, ``demo``, ``report``, ``compare``, ``fmus``
and ``check-kinematic``; the extras add:

- ``campaign``: Dask (``dask.distributed``), pyarrow and bokeh, for ``geosmc campaign`` and ``geosmc bench
  --campaign``;
- ``interop``: libcosimpy and ecospy, the other importers the exported FMUs and SSPs run in;
- ``docs``, ``lint``: building the documentation, ruff and mypy;
- ``test``: all of them.
"""
from __future__ import annotations

import importlib

__all__ = ["EXTRAS", "MissingExtra", "require"]

# extra -> the importable modules it provides
EXTRAS = {
    "campaign": ("dask", "distributed", "pyarrow"),
    "interop": ("libcosimpy", "ecospy"),
    "docs": ("sphinx", "numpydoc", "myst_parser"),
}


class MissingExtra(ImportError):
    """A module of an optional extra is not installed; the message names the extra to install."""


def require(extra: str, what: str) -> None:
    """Import every module of an extra, or raise :class:`MissingExtra` in one line.

    Parameters
    ----------
    extra : str
        A key of :data:`EXTRAS` (``"campaign"``, ``"interop"``, ``"docs"``).
    what : str
        What needs it, for the message (e.g. ``"geosmc campaign"``).

    Raises
    ------
    MissingExtra
        ``"<what> needs the [<extra>] extra: pip install 'geosmc[<extra>]' (missing: <module>)"``.
    KeyError
        ``extra`` is not a known extra.

    Examples
    --------
    >>> require("campaign", "geosmc campaign")  # doctest: +SKIP
    """
    for module in EXTRAS[extra]:
        try:
            importlib.import_module(module)
        except ImportError as exc:
            raise MissingExtra(f"{what} needs the [{extra}] extra: pip install 'geosmc[{extra}]' "
                               f"(missing: {module})") from exc

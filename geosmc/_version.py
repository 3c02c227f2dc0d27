"""The version of geosmc: its one source (pyproject.toml reads it; ``geosmc.__version__`` re-exports it)."""

__version__ = "0.1.0"

"""geosmc — geometric sliding-mode control for mechanical systems with symmetry (Espindola & Tang)."""
__version__ = "0.1.0"

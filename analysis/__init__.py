"""Lyapunov-rate analysis of geosmc's closed loops (never imported by geosmc itself; the CLI imports it lazily).

Modules: models (NonlinearIOSystems in error coordinates), linear (linearization, poles, certified rate,
differentiability test), bounds (the proofs' constants), empirical (RK4 batches and decay fits), sweep (gain grid),
cases (one verdict per system and gain set), report (write_report).
"""

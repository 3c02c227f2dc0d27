"""Numbers and poles as the report pages print them: 4 significant digits, poles as ``a ± bi`` with each conjugate
pair merged into one entry and real poles as plain numbers."""
from __future__ import annotations

import math

SIG = 4  # significant digits of every number on the report pages


def num(x, sig: int = SIG) -> str:
    """``x`` to ``sig`` significant digits (``—`` for None; ``inf``, ``-inf``, ``nan``)."""
    if x is None:
        return "—"
    try:
        x = float(x)
    except (TypeError, ValueError):
        return str(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return format(x, f".{sig}g")


def _is_real(re_: float, im: float) -> bool:
    return abs(im) <= 1e-12 * max(1.0, abs(re_))


def poles(ps, sig: int = SIG) -> str:
    """Poles given as (re, im) pairs or complex numbers, e.g. ``-0.01, -0.02 ± 0.5i``: a conjugate pair is written
    once (its partner with Im < 0 is matched and dropped), an imaginary part within round-off of 0 makes a real pole;
    ordered as given (the first of each pair)."""
    vals = [complex(p) if not isinstance(p, (list, tuple)) else complex(float(p[0]), float(p[1])) for p in ps]
    used = [False] * len(vals)
    out = []
    for i, z in enumerate(vals):
        if used[i]:
            continue
        used[i] = True
        if _is_real(z.real, z.imag):
            out.append(num(z.real, sig))
            continue
        # the conjugate partner: the unused value nearest to conj(z)
        j = min((k for k in range(len(vals)) if not used[k]), key=lambda k: abs(vals[k] - z.conjugate()), default=None)
        if j is not None and abs(vals[j] - z.conjugate()) <= 1e-9 * max(1.0, abs(z)):
            used[j] = True
            out.append(f"{num(z.real, sig)} ± {num(abs(z.imag), sig)}i")
        else:  # no partner (a complex pole of a non-real matrix)
            out.append(f"{num(z.real, sig)} {'+' if z.imag > 0 else '−'} {num(abs(z.imag), sig)}i")
    return ", ".join(out)

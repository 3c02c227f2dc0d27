"""Def. 3.1's properties measured over the whole group, scale by scale, and the controller's singular set located
numerically.

Domains (each row of the tables states its own):
- SE(2): translations p uniform in the box [−s, s]² for s = 0.1, 1, 3, 10, 100 m, heading θ uniform in (−π, π];
- SO(3): rotation angle ϑ uniform (log-uniform in the two outer bands) in the bands (0, 1e-3], (1e-3, 0.1],
  (0.1, 1], (1, π − 0.1], (π − 0.1, π − 1e-6], (π − 1e-6, π] with a uniform axis: all of SO(3), with the samples
  concentrated near e and near the cut locus ϑ = π.

For each property the fraction of samples where it fails and the worst sample are reported; for (iv) the worst
sample is refined by Nelder–Mead (in log coordinates, inside the domain), since the infimum of y can sit on a set of
measure zero (the smooth SE(2) controller: y = 0 on the curve where ξ_u vanishes).

``singular_set`` compares the paper's O (Def. 3.1: the zeros of ξ_u other than e; the paper also calls it "the
critical points of V different from e") with what is measured: the zeros of ξ_u (minimised |ξ_u| away from e), and
where ξ_u jumps and where V has a kink, along random paths through the group (the paths cross θ = ±π / ϑ = π).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from ..lie import SE2, SO3

SE2_SCALES = (0.1, 1.0, 3.0, 10.0, 100.0)
SO3_BANDS = ((0.0, 1e-3), (1e-3, 0.1), (0.1, 1.0), (1.0, math.pi - 0.1), (math.pi - 0.1, math.pi - 1e-6),
             (math.pi - 1e-6, math.pi))


def _unit(rng, n):
    v = rng.normal(size=n)
    return v / np.linalg.norm(v)


def domains(group):
    """[(label, sampler(rng, n) -> list of g)] covering the group."""
    if group is SE2:
        return [(f"|p_x|, |p_y| ≤ {s:g} m, θ ∈ (−π, π]",
                 (lambda s: lambda rng, n: [SE2.from_pose(*rng.uniform(-s, s, 2), rng.uniform(-math.pi, math.pi))
                                            for _ in range(n)])(s)) for s in SE2_SCALES]
    if group is SO3:
        out = []
        for lo, hi in SO3_BANDS:
            def f(rng, n, lo=lo, hi=hi):
                if lo == 0.0:
                    th = 10 ** rng.uniform(-9, math.log10(hi), n)
                elif hi == math.pi:
                    th = math.pi - 10 ** rng.uniform(-12, math.log10(math.pi - lo), n)
                else:
                    th = rng.uniform(lo, hi, n)
                return [SO3.exp(t * _unit(rng, 3)) for t in th]
            out.append((f"ϑ ∈ ({lo:.6g}, {hi:.6g}] rad", f))
        return out
    raise TypeError(f"no domains for {group!r}")


def _props(kin, g, tol):
    """Per-sample defects: (ii) |ξ_u(g⁻¹) + ξ_u(g)|, (iii) ⟨dV, −gξ_u⟩, (iv) y, dV relative FD error."""
    G = kin.group
    u = kin.xi_u(g)
    d2 = float(np.linalg.norm(kin.xi_u(G.inverse(g)) + u))
    V = kin.V(g)
    dV = kin.dV(g)
    desc = -float(dV @ u)
    y = -desc / V if V > 0 else float("nan")
    fd_err = float("nan")
    if not kin.in_singular_set(g, 1e-3):
        h = 1e-6 * min(1.0, float(np.linalg.norm(G.log(g))))
        fd = np.array([(kin.V(G.multiply(g, G.exp(h * e))) - kin.V(G.multiply(g, G.exp(-h * e)))) / (2 * h)
                       for e in np.eye(G.dim)])
        fd_err = float(np.linalg.norm(fd - dV) / max(np.linalg.norm(fd), 1e-12 * max(1.0, V)))
    return {"ii": (d2, d2 > tol * max(1.0, float(np.linalg.norm(u)))),
            "iii": (desc, desc >= 0.0),
            "iv": (y, not y > 0),
            "dV": (fd_err, fd_err > 1e-5)}


def _refine_y(kin, g0, label, maxiter: int = 400):
    """Nelder–Mead on y(exp(z)) from log(g0), z kept near the start (same domain scale)."""
    G = kin.group
    z0 = G.log(g0)
    r = max(float(np.linalg.norm(z0)), 1e-12)

    def obj(w):
        z = z0 + r * 0.5 * np.tanh(w)  # stay within ±r/2 of the start
        V = kin.V(G.exp(z))
        return kin.y(G.exp(z)) if V > 0 else np.inf

    res = optimize.minimize(obj, np.zeros(G.dim), method="Nelder-Mead",
                            options={"maxiter": maxiter, "xatol": 1e-12, "fatol": 1e-14})
    return float(res.fun), (z0 + r * 0.5 * np.tanh(res.x)).tolist()


def check_by_scale(kin, n: int = 300, seed: int = 0, tol: float = 1e-9, refine: bool = True,
                   refine_maxiter: int = 400) -> list:
    """One row per domain: for (ii), (iii), (iv), dV the fraction of samples failing and the worst sample (log g)."""
    rng = np.random.default_rng(seed)
    rows = []
    for label, sampler in domains(kin.group):
        gs = sampler(rng, n)
        per = [_props(kin, g, tol) for g in gs]
        row = {"domain": label, "n": n}
        for k, worst_is_max in (("ii", True), ("iii", True), ("iv", False), ("dV", True)):
            vals = np.array([p[k][0] for p in per], float)
            fails = np.array([p[k][1] for p in per], bool)
            ok = np.isfinite(vals)
            if not ok.any():
                row[k] = {"fail_fraction": 0.0, "worst": None, "at_log_g": None, "n_evaluated": 0}
                continue
            idx = np.nonzero(ok)[0]
            j = idx[np.argmax(vals[ok])] if worst_is_max else idx[np.argmin(vals[ok])]
            row[k] = {"fail_fraction": float(fails[ok].mean()), "worst": float(vals[j]),
                      "at_log_g": np.round(kin.group.log(gs[j]), 6).tolist(), "n_evaluated": int(ok.sum())}
        if refine and row["iv"]["worst"] is not None:
            j = np.argsort([p["iv"][0] if np.isfinite(p["iv"][0]) else np.inf for p in per])[:3]
            best = min((_refine_y(kin, gs[i], label, refine_maxiter) for i in j), key=lambda t: t[0])
            row["iv"]["refined_inf"] = best[0]
            row["iv"]["refined_at_log_g"] = np.round(best[1], 6).tolist()
            if not best[0] > 1e-6 * max(1.0, row["iv"]["worst"]):
                row["iv"]["fail_fraction_note"] = "inf y → 0 on a set of measure zero (found by refinement)"
        rows.append(row)
    return rows


# -------------------------------------------------------------------------------------------------------------
def _paths(group, rng, n_paths: int):
    """Continuous paths s ∈ [0, 1] ↦ g(s) through the group that cross θ = ±π (SE(2)) or ϑ = π (SO(3))."""
    out: list = []
    for _ in range(n_paths):
        if group is SE2:
            a = np.concatenate([rng.uniform(-2, 2, 2), [rng.uniform(-math.pi, math.pi)]])
            b = np.concatenate([rng.uniform(-2, 2, 2), [a[2] + rng.choice([-1, 1]) * rng.uniform(math.pi, 2 * math.pi)]])
            out.append(lambda s, a=a, b=b: SE2.from_pose(*((1 - s) * a + s * b)))
        else:
            n = _unit(rng, 3)
            t0, t1 = rng.uniform(0.2, 1.5), rng.uniform(3.5, 6.0)  # through ϑ = π (the angle wraps)
            R0 = SO3.exp(rng.uniform(-0.3, 0.3, 3))
            out.append(lambda s, n=n, t0=t0, t1=t1, R0=R0: R0 @ SO3.exp(((1 - s) * t0 + s * t1) * n))
    return out


def _classify(kin, g) -> str:
    G = kin.group
    z = G.log(g)
    if G is SE2:
        tags = []
        if math.pi - abs(z[2]) < 1e-5:
            tags.append("θ = ±π")
        if abs(z[0]) < 1e-5:
            tags.append("z_x = 0")
        if math.hypot(z[0], z[1]) < 1e-5:
            tags.append("v_z = 0")
        if math.pi - abs(z[2]) < 1e-5 and abs(np.asarray(g)[1, 2]) < 1e-5:
            tags.append("in O_SE(2)")
        return ", ".join(tags) or "elsewhere"
    return "ϑ = π" if math.pi - float(np.linalg.norm(z)) < 1e-5 else "elsewhere"


def _locate(f, s0, s1, n_iter: int = 45):
    """Bisect [s0, s1] on which f jumps: keep the half with the larger change."""
    for _ in range(n_iter):
        m = 0.5 * (s0 + s1)
        if np.linalg.norm(f(m) - f(s0)) >= np.linalg.norm(f(s1) - f(m)):
            s1 = m
        else:
            s0 = m
    return 0.5 * (s0 + s1), float(np.linalg.norm(f(s1) - f(s0)))


def singular_set(kin, n_paths: int = 60, n_points: int = 400, seed: int = 1, n_zero_starts: int = 200,
                 n_refine: int = 5, maxiter: int = 2000) -> dict:
    """Zeros of ξ_u away from e, and where ξ_u jumps / V has a kink along random paths (see the module docstring)."""
    G = kin.group
    rng = np.random.default_rng(seed)
    jumps: dict[str, int] = {}
    kinks: dict[str, int] = {}
    s = np.linspace(0.0, 1.0, n_points)
    for path in _paths(G, rng, n_paths):
        U = np.array([kin.xi_u(path(x)) for x in s])
        V = np.array([kin.V(path(x)) for x in s])
        dU = np.linalg.norm(np.diff(U, axis=0), axis=1)
        dVs = np.diff(V) / np.diff(s)
        typical = np.median(dU) + 1e-12
        for k in np.nonzero(dU > 50 * typical + 1e-3)[0]:
            sm, size = _locate(lambda x: kin.xi_u(path(x)), s[k], s[k + 1])
            if size > 1e-6:
                tag = _classify(kin, path(sm))
                jumps[tag] = jumps.get(tag, 0) + 1
        ddV = np.abs(np.diff(dVs))
        typ = np.median(ddV) + 1e-15
        hits = np.nonzero(ddV > 50 * typ + 1e-6 * (np.max(np.abs(dVs)) + 1e-15))[0]
        for k in hits[np.concatenate([[True], np.diff(hits) > 1])] if hits.size else hits:  # one per crossing
            # a kink of V in [s[k], s[k + 2]]: zoom three times onto the largest change of the secant slope; a kink
            # keeps a slope gap of O(1) while a smooth V's gap shrinks with the spacing (2/400/50³ here)
            lo, hi = s[k], s[k + 2]
            for _ in range(3):
                x = np.linspace(lo, hi, 51)
                sl = np.diff([kin.V(path(v)) for v in x]) / np.diff(x)
                j = int(np.argmax(np.abs(np.diff(sl))))
                gap = abs(sl[j + 1] - sl[j])
                lo, hi = x[j], x[j + 2]
            if gap > 1e-3 * (np.max(np.abs(dVs)) + 1e-15):
                tag = _classify(kin, path(0.5 * (lo + hi)))
                kinks[tag] = kinks.get(tag, 0) + 1
    # zeros of ξ_u away from e: minimise |ξ_u(g)| / min(1, |log g|) from random starts with |log g| ≥ 0.05
    best = (np.inf, None)
    starts = []
    for _ in range(n_zero_starts):
        if G is SE2:
            g = SE2.from_pose(*rng.uniform(-2, 2, 2), rng.uniform(-math.pi, math.pi))
        else:
            g = SO3.exp(rng.uniform(0.05, math.pi) * _unit(rng, 3))
        z = G.log(g)
        if np.linalg.norm(z) >= 0.05:
            starts.append((float(np.linalg.norm(kin.xi_u(g))) / min(1.0, float(np.linalg.norm(z))), z))
    starts.sort(key=lambda t: t[0])

    def obj(z):
        nz = float(np.linalg.norm(z))
        if nz < 0.05:
            return np.inf
        return float(np.linalg.norm(kin.xi_u(G.exp(z)))) / min(1.0, nz)

    for _, z in starts[:n_refine]:
        r = optimize.minimize(obj, z, method="Nelder-Mead", options={"maxiter": maxiter, "xatol": 1e-12,
                                                                      "fatol": 1e-15})
        if r.fun < best[0]:
            best = (float(r.fun), r.x)
    zero_at = None if best[1] is None else np.round(best[1], 6).tolist()
    return {"xi_u_jumps": jumps, "V_kinks": kinks, "n_paths": n_paths,
            "min_xi_u_ratio_off_e": best[0], "min_xi_u_at_log_g": zero_at,
            "min_xi_u_where": None if best[1] is None else _classify(kin, G.exp(best[1])),
            "xi_u_vanishes_off_e": bool(best[0] < 1e-6)}


def format_scale_table(name: str, rows: list) -> str:
    """Markdown table: per domain, fraction failing and worst value of each property."""
    L = [f"**{name}**", "", "| domain | n | (ii) fail | (ii) worst | (iii) fail | (iii) worst ⟨dV, −gξ_u⟩ | (iv) fail "
         "| (iv) inf y (sampled / refined) | dV fail | dV worst rel. err |", "|---|---|---|---|---|---|---|---|---|---|"]

    def f(x, fmt=".3g"):
        return "—" if x is None else format(x, fmt)

    for r in rows:
        iv = r["iv"]
        L.append(f"| {r['domain']} | {r['n']} | {f(r['ii']['fail_fraction'], '.2f')} | {f(r['ii']['worst'])} | "
                 f"{f(r['iii']['fail_fraction'], '.2f')} | {f(r['iii']['worst'])} | {f(iv['fail_fraction'], '.2f')} | "
                 f"{f(iv['worst'])} / {f(iv.get('refined_inf'))} | {f(r['dV']['fail_fraction'], '.2f')} | "
                 f"{f(r['dV']['worst'])} |")
    return "\n".join(L)

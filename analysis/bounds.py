"""Lyapunov bounds from the proofs of Lemma 3.2 / Thm 3.3 (spacecraft) and Thm 4.2 (unicycle), computed numerically
for given parameters and gains.

Spacecraft. dW/dt = −λ y(R_e) V − k_s 𝕄(ς, ς) = −λ y V − 2k_s (½𝕄(ς, ς)) ⇒ W-rate ≥ min{λ y_inf, 2k_s} on U
(the paper states min{λ y_inf, k_s}, more conservative). W is quadratic near e (V ≈ ‖x‖²/4), so the state decays at
half the W-rate. Near e, y → 2, which gives the local state rate min{λ, k_s}, the exact rate of the linearization's
Lyapunov function.

Unicycle. dW/dt ≤ −(λ y − ‖ξ_d‖/√(b₁γ_G)) V − 2k_s (½𝕄̄(ς̄, ς̄)); λ = λ′ sup‖ξ_d‖ / (inf y √(b₁γ_G)), λ′ > 1,
λ_W = min{(λ′ − 1) sup‖ξ_d‖/√(b₁γ_G), 2k_s}. Norms are Euclidean in the body coordinates (as in Appendix C).
"""
from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from geosmc.kinematic import SO3LogController
from geosmc.lie import SO3

from .models import V_vec, dV_vec, xi_u_vec, exp_pose_vec


# ---------------------------------------------------------------------------------------------------------------
# spacecraft
def so3_theta_max(eps: float) -> float:
    """U_R = {V < 2 − ε} = {ϑ < 4 arcsin(√((2 − ε)/4))}."""
    return 4.0 * math.asin(math.sqrt((2.0 - eps) / 4.0))


def random_rotations(n: int, rng) -> np.ndarray:
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return np.array([SO3.from_quaternion(qq) for qq in q])


def so3_y_inf(eps: float = 1e-3, n_samples: int = 4000, seed: int = 0, kin=None) -> dict:
    """inf of y(R) = −⟨dV; −Rξ_u⟩/V over U_R = {V < 2 − ε}, by uniform sampling of SO(3) (Haar) and a Nelder–Mead
    refinement from the worst samples. Compared with the closed form y(ϑ) = ϑ sin(ϑ/2)/(4 sin²(ϑ/4)) (π/2 at ϑ = π).

    For the default controller (kin None) the result — a pure function of (eps, n_samples, seed) and of the code
    that computes it — is kept in the user cache (geosmc.cosim.native.cache_dir(), keyed by those arguments and the
    sources of this module, the controller and SO(3)): `geosmc report SPEC --check` then costs a few seconds less
    per process. The cached value is the computed one (JSON keeps every float exactly)."""
    if kin is None:
        return _cached(_so3_y_inf, eps, n_samples, seed)
    return _so3_y_inf(eps, n_samples, seed, kin)


def _cached(fn, *args) -> dict:
    import hashlib
    import json
    import os
    import tempfile
    from pathlib import Path

    import geosmc.kinematic.base as _base
    import geosmc.kinematic.so3_log as _kin
    import geosmc.lie.so3 as _so3
    from geosmc.cosim.native import cache_dir

    h = hashlib.sha256(repr((fn.__name__, args)).encode())
    for mod in (__file__, _kin.__file__, _base.__file__, _so3.__file__):
        h.update(Path(mod).read_bytes())
    path = cache_dir() / f"{fn.__name__.strip('_')}-{h.hexdigest()[:20]}.json"
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        pass
    out = fn(*args)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "w") as f:
            json.dump(out, f)
        os.replace(tmp, path)
    except OSError:
        pass  # an unwritable cache only costs the computation next time
    return out


def _so3_y_inf(eps: float, n_samples: int, seed: int, kin=None) -> dict:
    kin = kin or SO3LogController()
    rng = np.random.default_rng(seed)
    th_max = so3_theta_max(eps)
    Rs = random_rotations(n_samples, rng)
    ys, xs = [], []
    for R in Rs:
        if kin.V(R) >= 2.0 - eps or kin.V(R) == 0.0:
            continue
        ys.append(kin.y(R))
        xs.append(SO3.log(R))
    ys = np.array(ys)
    xs = np.array(xs)
    sample_min = float(np.min(ys))

    def to_ball(u):
        nu = np.linalg.norm(u)
        return th_max * u / (1.0 + nu) if nu > 0 else u

    def obj(u):
        x = to_ball(u)
        if np.linalg.norm(x) < 1e-8:
            return 2.0
        return kin.y(SO3.exp(x))

    best = sample_min
    for i in np.argsort(ys)[:3]:
        x = xs[i]
        nx = np.linalg.norm(x)
        r = nx / th_max
        u0 = x / nx * (r / (1.0 - r))  # inverse of to_ball
        res = optimize.minimize(obj, u0, method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14,
                                                                        "maxiter": 4000})
        best = min(best, float(res.fun))
    return {"eps": eps, "theta_max": th_max, "n_samples": int(len(ys)), "sample_min": sample_min, "y_inf": best,
            "y_at_theta_max": SO3LogController.y_analytic(th_max), "y_at_pi": math.pi / 2, "y_at_identity": 2.0,
            "sample_max": float(np.max(ys))}


def so3_y_inf_closed_form(eps: float = 1e-3) -> dict:
    """inf of y over U_R = {V < 2 − ε} in closed form. y(R) depends on ϑ only: ⟨dV, ξ_u⟩ = (sin(ϑ/2)/ϑ)‖x‖² =
    ϑ sin(ϑ/2) and V = 4 sin²(ϑ/4), so y(ϑ) = ϑ sin(ϑ/2)/(4 sin²(ϑ/4)), which decreases from 2 (ϑ → 0) to π/2
    (ϑ = π); the infimum over U_R is y(ϑ_max) (monotonicity and the sampled infimum: tests)."""
    th_max = so3_theta_max(eps)
    y = SO3LogController.y_analytic(th_max)
    return {"eps": eps, "theta_max": th_max, "n_samples": 0, "sample_min": None, "y_inf": y, "y_at_theta_max": y,
            "y_at_pi": math.pi / 2, "y_at_identity": 2.0, "sample_max": None, "method": "closed form"}


def so3_quadratic_form_V(h: float = 1e-4) -> np.ndarray:
    """Hessian of V(exp(x)) at x = 0 by central differences (expected ½I, i.e. V ≈ ‖x‖²/4)."""
    kin = SO3LogController()
    E = np.eye(3)
    Hm = np.zeros((3, 3))
    f = lambda x: kin.V(SO3.exp(x))
    for i in range(3):
        for j in range(3):
            Hm[i, j] = (f(h * E[i] + h * E[j]) - f(h * E[i] - h * E[j]) - f(-h * E[i] + h * E[j])
                        + f(-h * E[i] - h * E[j])) / (4 * h * h)
    return Hm


def spacecraft_bounds(sc, lambda_: float, k_s: float, *, y_info: dict | None = None) -> dict:
    """All rates of Lemma 3.2 / Thm 3.3 for the spacecraft ``sc`` and gains (λ, k_s), in 1/s."""
    y_info = y_info or so3_y_inf()
    y_inf = y_info["y_inf"]
    HV = so3_quadratic_form_V()
    P_W = np.zeros((6, 6))
    P_W[:3, :3] = 0.5 * HV  # V ≈ ½ xᵀ(HV)x
    P_W[3:, 3:] = 0.5 * sc.M()
    ev = np.linalg.eigvalsh(P_W)
    w_rate = min(lambda_ * y_inf, 2.0 * k_s)
    paper_w = min(lambda_ * y_inf, k_s)
    return {
        "y_inf": y_inf,
        "y_info": y_info,
        "V_hessian_at_identity": HV.tolist(),
        "W_quadratic_form_eigs": ev.tolist(),
        "W_quadratic_form_cond": float(ev[-1] / ev[0]),
        "bound_w_rate": w_rate,  # corrected: min{λ y_inf, 2k_s}
        "bound_state_rate": 0.5 * w_rate,
        "paper_w_rate": paper_w,  # as stated: min{λ y_inf, k_s}
        "paper_state_rate": 0.5 * paper_w,
        "local_w_rate": min(2.0 * lambda_, 2.0 * k_s),  # y(e) = 2
        "local_state_rate": min(lambda_, k_s),
    }


# ---------------------------------------------------------------------------------------------------------------
# unicycle
def sample_se2_log(n: int, rng, r_max: float = 2.0, r_min: float = 0.0, theta_max: float = math.pi - 1e-3,
                   log_radius: bool = False) -> np.ndarray:
    """Samples z = log(g)^∨ with θ ∈ (−θ_max, θ_max) and ‖z‖ ∈ [r_min, r_max] (uniform direction)."""
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    if log_radius and r_min > 0:
        r = np.exp(rng.uniform(math.log(r_min), math.log(r_max), n))
    else:
        r = rng.uniform(r_min, r_max, n)
    z = d * r[:, None]
    z[:, 2] = np.clip(z[:, 2], -theta_max, theta_max)
    return z


def ad_diff_norms(z):
    """‖Ad_e − Ad_{g⁻¹}‖ (Frobenius and spectral) for g = exp(z), batch. Ad_{g⁻¹} = [[Rᵀ, JRᵀp], [0, 1]], so
    I − Ad_{g⁻¹} = [[I − Rᵀ, −JRᵀp], [0, 0]]."""
    z = np.atleast_2d(z)
    px, py, th = exp_pose_vec(z)
    c, s = np.cos(th), np.sin(th)
    D = np.zeros((len(th), 3, 3))
    D[:, 0, 0], D[:, 0, 1], D[:, 1, 0], D[:, 1, 1] = 1 - c, -s, s, 1 - c  # I − Rᵀ
    qx, qy = c * px + s * py, -s * px + c * py  # Rᵀp
    D[:, 0, 2], D[:, 1, 2] = qy, -qx  # −J q = (q_y, −q_x)
    return np.linalg.norm(D, "fro", axis=(1, 2)), np.linalg.norm(D, 2, axis=(1, 2))


def se2_gamma_check(k_1=0.01, k_2=0.1, k_b=10.0, n_samples=4000, seed=1, r_max=2.0) -> dict:
    """Assumption 4.1 with γ = k₁/8 (Appendix C): inf over samples of V(g)/‖Ad_e − Ad_{g⁻¹}‖²."""
    rng = np.random.default_rng(seed)
    z = sample_se2_log(n_samples, rng, r_max=r_max)
    z = np.vstack([z, sample_se2_log(n_samples // 2, rng, r_max=1e-2, r_min=1e-6, log_radius=True)])
    V = V_vec(z, k_1, k_2)
    nf, n2 = ad_diff_norms(z)
    ok = nf > 0
    rf = V[ok] / nf[ok] ** 2
    r2 = V[ok] / n2[ok] ** 2
    # the k₁-part alone (β = 0 everywhere is allowed: directions along the x-axis)
    V1 = 0.5 * k_1 * np.sum(z * z, axis=1)
    r1 = V1[ok] / nf[ok] ** 2
    return {"gamma_claimed": k_1 / 8.0, "inf_ratio_frobenius": float(np.min(rf)), "inf_ratio_spectral": float(np.min(r2)),
            "inf_ratio_without_beta_term": float(np.min(r1)), "holds": bool(np.min(r1) >= k_1 / 8.0 * (1 - 1e-12)),
            "n_samples": int(ok.sum())}


def se2_b1_by_radius(k_1=0.01, k_2=0.1, radii=(1.0, 1e-1, 1e-2, 1e-3), n_samples=4000, seed=2) -> list:
    """inf V/‖dV‖² over samples on the sphere ‖z‖ = r (an upper bound of b₁ on any ball containing it; b₁ is the
    constant of the Morse-function inequality V ≥ b₁‖dV‖² near e).

    Along v_z → 0 with β ≠ 0 fixed, V → k₂β²/2 while ‖dV‖ ~ k₂|β|/‖v_z‖ → ∞: the infimum scales like r² and b₁ = 0
    on every neighbourhood of e."""
    rng = np.random.default_rng(seed)
    out = []
    for r in radii:
        z = sample_se2_log(n_samples, rng, r_max=r, r_min=r)
        V = V_vec(z, k_1, k_2)
        dV = dV_vec(z, k_1, k_2)
        n2 = np.sum(dV * dV, axis=1)
        ratio = V / n2
        out.append({"radius": float(r), "b1_sampled": float(np.min(ratio)), "b1_over_r2": float(np.min(ratio) / r**2)})
    return out


def se2_y_samples(k_1=0.01, k_2=0.1, k_b=10.0, n_samples=6000, seed=3, r_max=2.0) -> dict:
    """y(g) = ⟨dV, ξ_u⟩/V over U_SE(2) = {θ ∈ (−π, π), β ≠ 0}, sampled globally and near e."""
    rng = np.random.default_rng(seed)
    res = {}
    for name, (lo, hi) in {"global": (0.0, r_max), "near_identity": (1e-5, 1e-2)}.items():
        z = sample_se2_log(n_samples, rng, r_max=hi, r_min=lo, log_radius=lo > 0)
        V = V_vec(z, k_1, k_2)
        y = np.sum(dV_vec(z, k_1, k_2) * xi_u_vec(z, k_b), axis=1) / V
        res[name] = {"inf": float(np.min(y)), "median": float(np.median(y)), "sup": float(np.max(y)),
                     "fraction_negative": float(np.mean(y <= 0)), "argmin_z": z[int(np.argmin(y))].tolist()}
    return res


def lemniscate_xi_d_sup(ref=None, n: int = 20001) -> dict:
    """sup over one period of ‖ξ_d(t)‖ (Euclidean) for the lemniscate, refined with a bounded scalar search."""
    from geosmc.references import Lemniscate

    ref = ref or Lemniscate()
    T = 2 * math.pi / min(ref.w_x, ref.w_y)
    ts = np.linspace(0.0, T, n)
    nrm = np.array([np.linalg.norm(ref(t).xi_d) for t in ts])
    i = int(np.argmax(nrm))
    dt = ts[1] - ts[0]
    r = optimize.minimize_scalar(lambda t: -np.linalg.norm(ref(t).xi_d), bounds=(ts[i] - dt, ts[i] + dt),
                                 method="bounded", options={"xatol": 1e-10})
    s = max(float(-r.fun), float(nrm[i]))
    nu = np.array([ref(t).xi_d[0] for t in ts])
    om = np.array([ref(t).xi_d[2] for t in ts])
    return {"sup_norm": s, "period": T, "nu_min": float(nu.min()), "nu_max": float(nu.max()),
            "omega_absmax": float(np.abs(om).max()), "t_argmax": float(r.x)}


def unicycle_bounds(lambda_=1.5, k_s=2.2, k_b=10.0, k_1=0.01, k_2=0.1, *, quick: bool = False) -> dict:
    """The quantities of Thm 4.2's proof and whether the paper's gains satisfy its hypotheses."""
    n = 1500 if quick else 6000
    gam = se2_gamma_check(k_1, k_2, k_b, n_samples=n)
    b1 = se2_b1_by_radius(k_1, k_2, n_samples=n)
    yinfo = se2_y_samples(k_1, k_2, k_b, n_samples=n)
    xd = lemniscate_xi_d_sup(n=4001)  # the sup is refined by a bounded scalar search around the best sample
    gamma = k_1 / 8.0
    y_inf = yinfo["global"]["inf"]
    sup = xd["sup_norm"]
    rows = []
    for b in b1:
        b1v = b["b1_sampled"]
        c = sup / math.sqrt(b1v * gamma)
        lam_p = lambda_ * y_inf / c if y_inf > 0 else float("nan")
        lam_W = min(lambda_ * y_inf - c, 2.0 * k_s)
        rows.append({"radius": b["radius"], "b1": b1v, "lambda_prime": lam_p, "lambda_W": lam_W,
                     "lambda_required_for_lambda_prime_1": c / y_inf if y_inf > 0 else float("inf")})
    return {
        "gamma": gam,
        "b1_by_radius": b1,
        "b1": 0.0,
        "b1_note": "inf V/‖dV‖² over a ball of radius r scales like r² (V → k₂β²/2 ≠ 0 while ‖dV‖ → ∞ as v_z → 0): "
                   "b₁ = 0 on every neighbourhood of e, so √(b₁γ_G) = 0 and λ′ = 0 for every finite λ.",
        "y": yinfo,
        "y_inf": y_inf,
        "xi_d": xd,
        "sup_xi_d": sup,
        "hypotheses": {
            "k_b_gt_2": bool(k_b > 2.0), "k_b": k_b,
            "lambda_prime_gt_1": False,
            "lambda_prime_by_radius": rows,
            "y_inf_positive": bool(y_inf > 0),
        },
        "lambda_W": None,
        "lambda_W_note": "not defined: the theorem's hypothesis λ′ > 1 cannot be met (b₁ = 0); the only finite part "
                         "of the bound is the ς̄-term 2k_s.",
        "sliding_w_rate": 2.0 * k_s,
    }

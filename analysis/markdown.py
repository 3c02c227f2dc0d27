"""The report's text: markdown tables of every case (rendered to HTML by analysis.html)."""
from __future__ import annotations

import math

import numpy as np

from .numfmt import num, poles as fmt_poles
from .paper_run import PAPER_GAINS as UNICYCLE_GAINS


def _f(x, fmt=".4g"):
    return num(x) if fmt == ".4g" else ("—" if x is None else format(x, fmt))


def report_markdown(sc_cases, uc, paper_summary, usweep=None) -> str:
    L = ["## Details", ""]
    L += ["All rates in 1/s. *measured* = −max Re λ of the linearization at the identity; *certified* = largest α for "
          "which the Lyapunov equation of A + αI has a positive-definite solution (bisection); *bound (state)* = "
          "½ min{λ y_inf, 2k_s} from the proof of Thm 3.3 (W-rate halved, W quadratic near e); *paper (state)* = "
          "½ min{λ y_inf, k_s} as stated; *local* = min{λ, k_s} (y(e) = 2). margin = measured − bound.", ""]
    L += ["## Spacecraft (Thm 3.3)", "",
          "| inertia | λ | k_s | poles | measured | certified | bound W | bound state | paper state | local | margin "
          "| verdict | sim fit | W ≤ envelope |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in sc_cases:
        poles = fmt_poles(c["poles"])
        td = c.get("time_domain", {})
        L.append(f"| {c['label']} | {c['gains']['lambda']} | {c['gains']['k_s']} | {poles} | {_f(c['measured_rate'])} "
                 f"| {_f(c['certified_rate'])} | {_f(c['bound_w_rate'])} | {_f(c['bound_state_rate'])} | "
                 f"{_f(c['paper_state_rate'])} | {_f(c['local_state_rate'])} | {_f(c['margin'])} | "
                 f"**{c['verdict']}** | {_f(td.get('fitted_rate'))} | {td.get('W_below_envelope', '—')} |")
    y = sc_cases[0]["y_inf"]
    L += ["", f"inf y over U_R = {{V < 2 − 1e-3}}: {y:.6f}, the closed form y(ϑ_max) = ϑ sin(ϑ/2)/(4 sin²(ϑ/4)) "
          "(y depends on ϑ only and decreases from 2 to π/2 ≈ 1.570796; the sampled + Nelder–Mead infimum agrees, "
          "tests/analysis/test_analysis_spacecraft_linear.py::test_y_inf_closed_form_equals_sampled_infimum). Numerical vs analytic Jacobians agree in every case "
          f"(max relative difference {max(c['jacobians']['rel_diff_A'] for c in sc_cases):.1e}).", ""]
    t = uc["theorem_4_2"]
    nd = uc["nondifferentiability"]
    L += ["## Unicycle (Thm 4.2) — Table 1, paper gains", "",
          f"**Verdict: {uc['verdict']}.** {nd['finding']}", "",
          f"- Directional test at e: continuity defect ‖f(εd) − f(0)‖ for ε = {nd['directional_test']['eps']}: "
          f"{[f'{v:.3g}' for v in nd['directional_test']['continuity_defect']]} (grows like 1/ε); components "
          f"without a Jacobian: {nd['directional_test']['components_without_jacobian']} (0–2: z, 3–4: ς̄).",
          f"- control.linearize max |entry| for eps = {nd['linearize_eps_spread']['eps']}: "
          f"{[f'{v:.3g}' for v in nd['linearize_eps_spread']['max_entry']]}.",
          f"- ξ_u along z = ε(1,1,0)/√2 for ε = 1e-2, 1e-5, 1e-8: {[[round(a, 4) for a in v] for v in nd['xi_u_along_diagonal_eps_1e-2_1e-5_1e-8']]} "
          f"→ (0, 0, −k_bπ/4 = {num(-UNICYCLE_GAINS['k_b'] * math.pi / 4)}), not 0.",
          f"- Property (ii): ξ_u(g⁻¹) + ξ_u(g) at z = (0.3, 0.2, 0.1) = {[float(num(v)) for v in nd['property_ii_defect_xi_u(g^-1)+xi_u(g)']]} ≠ 0.",
          "", "### Constants of the proof", "",
          f"- γ_G = k₁/8 = {t['gamma']['gamma_claimed']:.4g}: sampled inf V/‖Ad_e − Ad_g⁻¹‖²_F = "
          f"{t['gamma']['inf_ratio_frobenius']:.4g} (k₁-part alone {t['gamma']['inf_ratio_without_beta_term']:.4g}) → "
          f"{'holds' if t['gamma']['holds'] else 'violated'} (the sharper constant is k₁/4).",
          "- b₁ (V ≥ b₁‖dV‖² near e): sampled inf on spheres ‖z‖ = r: " +
          ", ".join(f"r={b['radius']:g}: {b['b1_sampled']:.3g}" for b in t["b1_by_radius"]) + f" → **b₁ = 0**. {t['b1_note']}",
          f"- inf y over U (sampled): {t['y_inf']:.4g} (near e: {t['y']['near_identity']['inf']:.4g}); "
          f"sup‖ξ_d‖ over the lemniscate: {t['sup_xi_d']:.4g} (ν_d ∈ [{t['xi_d']['nu_min']:.4g}, {t['xi_d']['nu_max']:.4g}]).",
          f"- Hypotheses: k_b = {t['hypotheses']['k_b']} > 2: {t['hypotheses']['k_b_gt_2']}; λ′ > 1: "
          f"{t['hypotheses']['lambda_prime_gt_1']} — λ′ with b₁ taken on the sphere r: " +
          ", ".join(f"r={row['radius']:g}: λ′={row['lambda_prime']:.3g} (needs λ ≥ {row['lambda_required_for_lambda_prime_1']:.3g})"
                    for row in t["hypotheses"]["lambda_prime_by_radius"]) + ". λ_W: " + t["lambda_W_note"],
          "", "### Empirical local rates (RK4, h = 1 ms, starts at ‖(z, ς̄)‖ = 1e-2)", "",
          "| reference | runs | rate min | median | max | W-rate median | floor | max excursion (×initial) |",
          "|---|---|---|---|---|---|---|---|"]
    for k, s in uc["empirical_rates"].items():
        L.append(f"| {k} | {s['n_runs']} | {s['rate_min']:.4g} | {s['rate_median']:.4g} | {s['rate_max']:.4g} | "
                 f"{s['w_rate_median']:.4g} | {s['floor_median']:.2g} | {s['excursion_max']:.3g} |")
    L += ["", "The theorem gives no finite λ_W to compare with (b₁ = 0). The measured rate of ‖I − g_e‖_F is ≈ λ = "
          f"{UNICYCLE_GAINS['lambda']}; W decays at about twice that. Trajectories started 1e-2 from e first leave to "
          "‖I − g_e‖_F ≈ 2.8 (θ_e ≈ π): the excursion does not shrink with the initial error (θ̇_e ≈ −λ(θ_e + "
          "k_bβ) with β = O(1)), so e is attractive but not Lyapunov-stable, and no estimate ‖x(t)‖ ≤ C‖x(0)‖e^{−αt} "
          "holds. Below ≈ 30× the floor the fixed-step error chatters (β jumps by π when z_x changes sign; floor ∝ h).",
          ""]
    if usweep is not None:
        L += ["### Unicycle gain sweep (empirical, straight line)", "",
              "rows k_s = " + str(usweep["k_s"]) + ", columns λ = " + str(usweep["lambda"]) + ":", ""]
        for ks, row in zip(usweep["k_s"], np.asarray(usweep["measured_rate"], float)):
            L.append(f"- k_s = {ks}: " + ", ".join("n/a" if not np.isfinite(v) else f"{v:.3g}" for v in row))
        L += ["", "The empirical local rate follows min{λ, k_s} closely (the value the spacecraft's local Lyapunov "
              "function gives); Thm 4.2 itself provides no number to compare with.", ""]
    if paper_summary:
        L += ["### Paper scenario", "", paper_summary, ""]
    return "\n".join(L)




def smooth_markdown(c, costs: dict | None = None) -> str:
    """The smooth_smc unicycle case: Jacobian, poles against the certified bound, Thm 4.2's constants, local runs,
    torque near the identity, and the cost on the paper's scenario."""
    t = c["theorem_4_2"]
    lg = c["linear_gains"]
    poles = fmt_poles(c["poles"])
    tq, tp = c["torque_near_identity"], c["torque_near_identity_paper"]
    L = ["## Unicycle with the smooth kinematic controller (kind `smooth_smc`, not in the paper)", "",
         "ξ_u = (c_ν dV_x, 0, c_ω dV_θ), V = k₁/2‖p‖² + k₂(1 − cos θ) + k₁₂ y sin θ (geosmc/kinematic/se2_smooth.py); "
         f"gains {', '.join(f'{k} = {num(v)}' for k, v in c['gains'].items())}; at e ξ_u ≈ (k_x z_x, 0, k_θθ + k_y z_y) with k_x = {lg['k_x']:.4g}, "
         f"k_θ = {lg['k_theta']:.4g}, k_y = {lg['k_y']:.4g} rad/m.", "",
         f"**Verdict: {c['verdict']}.** Measured (min fitted rate, lemniscate) {c['measured_rate']:.4g} 1/s ≥ bound "
         f"{c['bound_state_rate']:.4g} 1/s ({c['bound_kind']}; cond P = {c['bound_cond_P']:.3g}); frozen-time poles "
         f"along the lemniscate: −max Re λ ∈ [{c['frozen_rate_min']:.4g}, {c['frozen_rate_max']:.4g}] 1/s.", "",
         f"- Jacobian at e exists: control.linearize of the python-control loop and the hand-derived A_cl agree "
         f"(rel. difference {c['jacobians']['rel_diff_A']:.1e}); poles ({c['poles_reference']}): {poles} 1/s.",
         f"- Thm 4.2's constants: b₁ = {t['b1_closed_form_at_e']:.4g} (closed form at e, sampled on ‖z‖ = 1e-3: "
         f"{t['by_radius'][-1]['b1_sampled']:.4g}) > 0 now; γ_G = {t['gamma_closed_form_at_e']:.3g} (sampled "
         f"{t['by_radius'][-1]['gamma_sampled']:.3g}); but y along ker K = {', '.join(num(v) for v in (t['y_along_ker_K'].values() if isinstance(t['y_along_ker_K'], dict) else t['y_along_ker_K']))} for ε = 0.1, 0.01, 0.001 "
         f"→ inf y = 0. {t['note']}",
         f"- ‖τ‖ at distance ε from the sliding set's identity (max over 16 directions), ε = {tq['eps']}: smooth "
         f"{[f'{v:.3g}' for v in tq['tau_max']]} N m (∝ ε); paper {[f'{v:.3g}' for v in tp['tau_max']]} N m (∝ 1/ε).",
         f"- Decay rate over the last 10 s of 25 s RK4 (h = 1 ms) runs: ≥ {c['tail_rate_min']:.4g} 1/s in every run "
         "(no chattering floor).", "",
         "| reference | runs | rate min | median | max | W-rate median | tail rate min | final max | max excursion (×initial) |",
         "|---|---|---|---|---|---|---|---|---|"]
    for k, s in c["empirical_rates"].items():
        L.append(f"| {k} | {s['n_runs']} | {s['rate_min']:.4g} | {s['rate_median']:.4g} | {s['rate_max']:.4g} | "
                 f"{s['w_rate_median']:.4g} | {s['tail_rate_min']:.4g} | {s['final_max']:.2g} | {s['excursion_max']:.3g} |")
    L += ["", "The excursion ratio is the same from 1e-2 and from 1e-4 (linear behaviour near e: Lyapunov stable), "
          "whereas the paper's controller swings out to ‖I − g_e‖_F ≈ 2.8 from any distance.", ""]
    if costs:
        L += ["### Cost on the paper's scenario (Table 1, lemniscate, start (−1, −1, −π/4))", "",
              "| controller | run | t to ‖I − g_e‖_F < 1e-1 (s) | < 1e-2 | < 1e-3 | peak ‖τ‖ (N m) | RMS ‖τ‖ (N m) | final |",
              "|---|---|---|---|---|---|---|---|"]
        for name, (kind, k) in costs.items():
            L.append(f"| {name} | {kind} | {_f(k.get('t_settle_0.1'))} | {_f(k.get('t_settle_0.01'))} | "
                     f"{_f(k.get('t_settle_0.001'))} | {k['tau_peak']:.3g} | {k['tau_rms']:.3g} | "
                     f"{k['pose_error_final']:.2g} |")
        L.append("")
    return "\n".join(L)


PAPER_O = {"SO3LogController": "O_R = {tr R = −1} (ϑ = π)",
           "SE2LogController": "O_SE(2) = {θ_e = ±π, p_e = (p_x, 0)}",
           "SE2SmoothController": "(not in the paper) {p = 0, θ = π}, the saddle of V"}


def checker_markdown(checker: dict) -> str:
    """Def. 3.1 per scale (geosmc.kinematic.scales) and the singular set against the paper's O."""
    from geosmc.kinematic.scales import format_scale_table

    L = ["## Def. 3.1 over the whole group (kinematic checker, `geosmc check-kinematic`)", "",
         "Fraction of samples failing each property and the worst value, per domain; (iv)'s infimum also refined by "
         "Nelder–Mead. (ii): |ξ_u(g⁻¹) + ξ_u(g)| > 1e-9; (iii): ⟨dV, −gξ_u⟩ ≥ 0; (iv): y ≤ 0; dV: relative "
         "error against central differences of V > 1e-5.", ""]
    for name, c in checker.items():
        L += [format_scale_table(name, c["by_scale"]), ""]
    L += ["### Singular set: the paper's O against what is measured", "",
          "| controller | paper's O | ξ_u jumps at (count on random paths) | V kinks at | inf ‖ξ_u‖/‖log g‖ off e "
          "(where) |", "|---|---|---|---|---|"]
    for name, c in checker.items():
        s = c["singular_set"]
        L.append(f"| {name} | {PAPER_O.get(name, '—')} | {s['xi_u_jumps'] or 'none'} | {s['V_kinks'] or 'none'} | "
                 f"{s['min_xi_u_ratio_off_e']:.3g} ({s['min_xi_u_where']}) |")
    L += ["", "Def. 3.1 defines O as the zeros of ξ_u other than e. For SO(3) ξ_u has none (|ξ_u| = |log R|); O_R is "
          "where ξ_u jumps (the log's branch) and V has a kink (V = 2 − 2|cos(ϑ/2)|). For the paper's SE(2) ξ_u has "
          "no zero off e either but comes arbitrarily close to 0 near pure heading errors (v_z → 0); it jumps and V "
          "kinks on {z_x = 0} ∪ {θ = ±π}, a surface, not the curve O_SE(2) (where ξ_u = (0, 0, π ± k_bπ/2)). The "
          "smooth controller has neither jumps nor kinks; its ξ_u vanishes on a curve through e (Brockett), where "
          "V is not critical.", ""]
    return "\n".join(L)

"""The paper's 4-panel figure (Fig. Sim1 layout) and the spacecraft's wheel-speed panel."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PANELS = [("pose_error_fro", r"(a) $\|I_3 - g_e\|_F$"), ("xi_e_norm", r"(b) $\|\xi_e\|$"),
          ("varsigma_norm", r"(c) $\|\bar\varsigma\|$"), ("tau_norm", r"(d) $\|\tau\|$ (N m)")]


def four_panel(res, path, title: str = "", varsigma_label: str | None = None, reference=None):
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    for ax, (key, label) in zip(axes.ravel(), PANELS):
        if key == "varsigma_norm" and varsigma_label:
            label = varsigma_label
        y = np.asarray(res[key], dtype=float)
        ax.semilogy(res.t, np.maximum(y, 1e-16), lw=0.9, label=res.meta.get("backend", ""))
        if reference is not None:
            ax.semilogy(reference.t, np.maximum(np.asarray(reference[key]), 1e-16), "--", lw=0.8,
                        label=reference.meta.get("backend", "reference"))
            ax.legend(fontsize=7)
        ax.set_title(label, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def wheel_speeds(res, path, limit: float | None = None):
    fig, ax = plt.subplots(figsize=(8, 3.5))
    w = np.asarray(res["phi_dot"])
    for i in range(w.shape[1]):
        ax.plot(res.t, w[:, i] * 60 / (2 * np.pi), lw=0.9, label=rf"$\dot\phi_{i + 1}$")
    if limit:
        for s in (-1, 1):
            ax.axhline(s * limit * 60 / (2 * np.pi), color="r", ls=":", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("wheel speed (rpm)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)

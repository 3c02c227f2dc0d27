"""The figures of `geosmc simulate` and `geosmc compare` (issue 20), inspected as matplotlib Figure objects: one
wheel-speed unit (rad/s, on the axis label) and the data in it; ±τ_max dashed on the torque plots where a limit is
set (and not where none is); overlapping curves distinguishable by line style; every legend ≥ 8 pt."""
import numpy as np
import pytest

from geosmc.compare.html import figure as compare_figure
from geosmc.lie import SO3
from geosmc.scenarios import plots
from geosmc.simulate.result import SimulationResult

T = np.linspace(0.0, 10.0, 201)


def _result(tau_max=0.0, backend="fmu", scale=1.0):
    n = len(T)
    decay = scale * np.exp(-T) + 1e-6
    phi_dot = np.column_stack([30.0 * np.sin(T), -45.0 * np.cos(T), 12.5 * T])  # rad/s
    R = np.array([SO3.exp(np.array([0.1, -0.2, 0.3]) * np.exp(-t)) for t in T]).reshape(n, 9)
    series = {"pose_error_fro": decay, "xi_e_norm": 2 * decay, "varsigma_norm": 3 * decay, "tau_norm": 0.5 * decay,
              "phi_dot": phi_dot, "R": R}
    spec = {"plant": {"tau_max": tau_max}, "controller": {"kind": "geometric_smc", "lambda": 1.0}}
    return SimulationResult(t=T, series=series, meta={"backend": backend, "spec": spec})


def _lines_at(ax, y):
    return [ln for ln in ax.get_lines() if len(ln.get_ydata()) == 2 and np.allclose(ln.get_ydata(), [y, y])]


def _legend_sizes(fig):
    return [t.get_fontsize() for ax in fig.axes if ax.get_legend() is not None for t in ax.get_legend().get_texts()]


def test_wheel_speeds_are_rad_per_s_on_the_axis_and_in_the_data():
    res = _result()
    fig = plots.wheel_speeds(res, None, limit=60.0)
    ax = fig.axes[0]
    assert "(rad/s)" in ax.get_ylabel() and "rpm" not in ax.get_ylabel()
    drawn = [ln for ln in ax.get_lines() if len(ln.get_ydata()) > 2]
    assert len(drawn) == 3
    for j, ln in enumerate(drawn):  # the plotted values are φ̇ itself (rad/s), not converted
        assert np.max(np.abs(ln.get_ydata())) == pytest.approx(np.max(np.abs(res["phi_dot"][:, j])), rel=0, abs=0)
    assert len(_lines_at(ax, 60.0)) == 1 and len(_lines_at(ax, -60.0)) == 1  # the speed limit, in rad/s too
    cf = compare_figure({"a": {"result": res}}, "spacecraft")
    wheel_ax = cf.axes[3]
    assert "wheel speed" in wheel_ax.get_title() and "(rad/s)" in wheel_ax.get_ylabel()
    assert np.array_equal(wheel_ax.get_lines()[0].get_ydata(), np.max(np.abs(res["phi_dot"]), axis=1))


@pytest.mark.parametrize("tau_max", [0.2, 0.0])
def test_tau_max_is_drawn_dashed_where_set(tau_max):
    res = _result(tau_max)
    fig = plots.four_panel(res, None, title="t")
    tau_ax = fig.axes[3]
    assert "τ" in tau_ax.get_title()
    cf = compare_figure({"a": {"result": res}}, "spacecraft", tau_max=tau_max)
    for ax in (tau_ax, cf.axes[2]):  # ‖τ‖ on a log axis: +τ_max (the magnitude bound)
        at = _lines_at(ax, 0.2)
        if tau_max:
            assert len(at) == 1 and at[0].get_linestyle() == "--"
            assert any("τ_max" in t.get_text() for t in ax.get_legend().get_texts())
        else:
            assert at == [] and all(len(ln.get_ydata()) > 2 for ln in ax.get_lines())
    ax = fig.axes[0]  # on a linear axis both signs
    plots.draw_tau_max(ax, 0.3)
    assert len(_lines_at(ax, 0.3)) == 1 and len(_lines_at(ax, -0.3)) == 1


def test_overlapping_curves_differ_in_line_style():
    same = _result()
    cf = compare_figure({"geometric_smc": {"result": same}, "mrp_pd": {"result": same},
                         "quaternion_smc": {"result": same}}, "spacecraft",
                        robust_runs={"geometric_smc": {"result": same}})
    for ax in cf.axes:
        nominal = [ln for ln in ax.get_lines() if len(ln.get_ydata()) > 2][:3]
        assert len({str(ln.get_linestyle()) for ln in nominal}) == 3  # identical data, three styles
        widths = [ln.get_linewidth() for ln in nominal]
        assert widths == sorted(widths, reverse=True) and widths[0] > widths[-1]  # the first drawn shows around
    fig = plots.four_panel(_result(), None, reference=_result(backend="python"))
    for ax in fig.axes:
        fmu, py = [ln for ln in ax.get_lines() if len(ln.get_ydata()) > 2]
        assert fmu.get_linestyle() != py.get_linestyle() and fmu.get_linewidth() != py.get_linewidth()


def test_every_legend_is_at_least_8_pt():
    res = _result(0.2)
    figs = [plots.four_panel(res, None, reference=_result(0.2, backend="python")),
            plots.xy_path(SimulationResult(t=T, series={"x": np.cos(T), "y": np.sin(T), "x_d": np.cos(T),
                                                        "y_d": np.sin(T)}, meta={"backend": "fmu"}), None),
            plots.wheel_speeds(res, None, limit=50.0), plots.attitude_error_axes(res, None),
            compare_figure({"a": {"result": res}, "b": {"result": res}}, "spacecraft", tau_max=0.2)]
    for fig in figs:
        sizes = _legend_sizes(fig)
        assert sizes and min(sizes) >= 8

"""The sensitivity study's figure (siloflow.sensitivity.level_table)."""
from __future__ import annotations

import numpy as np

from .plotting import SIM, clean_errors, figure_function, new_figure, no_data, plus_minus
from .sensitivity import QUANTITIES, significant


@figure_function
def sensitivity(ds):
    """What moves the flow rate (siloflow.sensitivity.level_table): one panel per quantity,
    the relative change level / base - 1 [%] of every factor's levels with its error bar
    (seed means), rows sorted by the size of the change of W (largest at the top); filled
    markers where the change exceeds two standard errors."""
    rows = np.arange(1, ds.sizes["level"])
    order = rows[np.argsort(-np.nan_to_num(np.abs(ds.W_rel.values[rows]), nan=-1.0), kind="stable")][::-1]
    labels = [f"{ds.factor_label.values[i]}: {ds.level_value.values[i]} (base {ds.base_value.values[i]})"
              for i in order]
    fig = new_figure(17, 0.42 * len(order) + 3.0)
    axes = fig.subplots(2, 4, sharey=True)
    y = np.arange(len(order))
    for ax, (q, (label, _)) in zip(axes.flat, QUANTITIES.items()):
        rel, err = 100 * ds[q + "_rel"].values[order], 100 * ds[q + "_rel_err"].values[order]
        sig = significant(ds, q)[order]
        ok = np.isfinite(rel)
        ax.axvline(0.0, color="0.5", lw=1)
        for filled in (True, False):
            sel = ok & (sig == filled)
            ax.errorbar(rel[sel], y[sel], xerr=clean_errors(err[sel]), linestyle="none", marker="o",
                        color="#0072B2", markerfacecolor="#0072B2" if filled else "white", markeredgewidth=1.3)
        if not ok.any():
            no_data(ax)
        base, base_err = float(ds[q].values[0]), float(ds[q + "_err"].values[0])
        ax.set_title(f"{label}\nbase {plus_minus(base, base_err)}", fontsize=11)
        ax.set_xlabel("change against the base [%]")
        ax.set_yticks(y, labels)
        ax.grid(axis="x", color="0.9")
    w8, w8e = float(ds.W_over_eq8.values[0]), float(ds.W_over_eq8_err.values[0])
    fig.suptitle(f"{SIM}: one factor at a time around the base point; base W / Eq. 8 (paper's constants) = "
                 f"{plus_minus(w8, w8e)}; filled: change > 2 standard errors")
    return fig

"""Report captions with our numbers beside the paper's: a figure's description (its
workflow/report/*.rst) followed by the reproduction table's rows for that figure (the paper's
value, the configured campaign's and the ten points' values with errors, the verdict).

The captions are reStructuredText that Snakemake renders through Jinja2 and docutils; the rows
are escaped for both (``caption``).
"""
from __future__ import annotations

import pandas as pd

#: report captions built from reproduction-table rows: caption name -> the table's ``figure``
#: values it shows (a row on Figs. 4 and 8 appears under both and under the effective size)
FIGURE_ROWS = {
    "fig2": ("2",),
    "fig3": ("3b",),
    "fig4": ("4", "4, 8"),
    "fig5": ("5", "5b"),
    "fig6": ("6a", "6b"),
    "fig7": ("7b",),
    "fig8": ("8", "4, 8"),
    "effective_size": ("4, 8",),
}


def _rst(text: str) -> str:
    """Plain text as inline reStructuredText: markup characters and reference-forming trailing
    underscores escaped (so 'chi_f' stays, 'r_e_' cannot become a link)."""
    out = str(text).replace("\\", "\\\\")
    for ch in "*`|":
        out = out.replace(ch, "\\" + ch)
    words = [w[:-1] + "\\_" if w.endswith("_") else w for w in out.split(" ")]
    return " ".join(words)


def rows_for(frame: pd.DataFrame, name: str) -> pd.DataFrame:
    """The reproduction-table rows that caption ``name`` shows, in table order."""
    return frame[frame["figure"].astype(str).isin(FIGURE_ROWS[name])]


def caption(description: str, rows: pd.DataFrame) -> str:
    """The description, then one bullet per row: claim, the paper's value (and the tolerance it
    states), the campaign's and the ten points' values, the verdict and its reason."""
    text = description.rstrip() + "\n"
    if rows.empty:
        return text
    items = []
    for r in rows.itertuples():
        paper = r.paper if r.tolerance in ("", "-") else f"{r.paper} (tolerance: {r.tolerance})"
        parts = [f"paper {paper}", f"campaign {r.campaign or '-'}", f"ten points {r.points or '-'}",
                 f"verdict: {r.verdict}"]
        if r.reason:
            parts.append(f"why: {r.reason}")
        items.append(f"- **{_rst(r.claim)}**: " + "; ".join(_rst(p) for p in parts) + ".")
    block = "\n".join(items)
    return (f"{text}\nOur numbers beside the paper's (results/reproduction.csv):\n\n"
            f"{{% raw %}}\n{block}\n{{% endraw %}}\n")


def figure_captions(frame: pd.DataFrame, descriptions: dict) -> dict:
    """{name: caption} for every name of ``FIGURE_ROWS`` from {name: description text}.

    Raises ValueError naming a table ``figure`` value that no caption shows, so a new claim
    cannot drop out of the report unnoticed."""
    shown = {f for values in FIGURE_ROWS.values() for f in values}
    unknown = sorted(set(frame["figure"].astype(str)) - shown)
    if unknown:
        raise ValueError(f"reproduction rows with figure {unknown} belong to no caption; "
                         f"captions show {sorted(shown)} (siloflow.captions.FIGURE_ROWS)")
    missing = sorted(set(FIGURE_ROWS) - set(descriptions))
    if missing:
        raise ValueError(f"no description for caption(s) {missing}")
    return {name: caption(descriptions[name], rows_for(frame, name)) for name in FIGURE_ROWS}


__all__ = ["FIGURE_ROWS", "rows_for", "caption", "figure_captions"]

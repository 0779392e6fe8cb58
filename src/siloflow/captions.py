"""Report captions with our numbers beside the paper's: a figure's description (its
workflow/report/*.rst) followed by the reproduction table's rows for that figure (the paper's
value and the rule, the configured campaign's and the ten points' values with errors, the
verdict); which rows a caption shows follows from each claim's figure (siloflow.claims).

The captions are reStructuredText that Snakemake renders through Jinja2 and docutils; the rows
are escaped for both (``caption``).
"""
from __future__ import annotations

import pandas as pd

from .claims import CLAIMS


def figure_rows(claims=CLAIMS) -> dict:
    """{caption name: the claim keys it shows, in table order} from each claim's captions (a
    row on Figs. 4 and 8 appears under both)."""
    out = {}
    for c in claims:
        for name in c.captions:
            out.setdefault(name, []).append(c.key)
    return {name: tuple(keys) for name, keys in sorted(out.items())}


#: report captions built from reproduction-table rows: caption name -> the claim keys it shows
FIGURE_ROWS = figure_rows()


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
    return frame[frame["key"].astype(str).isin(FIGURE_ROWS[name])]


def caption(description: str, rows: pd.DataFrame) -> str:
    """The description, then one bullet per row: claim, the paper's value and the row's rule,
    the campaign's and the ten points' values, the verdict and its reason."""
    text = description.rstrip() + "\n"
    if rows.empty:
        return text
    items = []
    for r in rows.itertuples():
        paper = f"{r.paper} (rule: {r.rule})"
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

    Raises ValueError naming a table row (claim key) that no caption shows, so a claim cannot
    drop out of the report unnoticed."""
    shown = {k for values in FIGURE_ROWS.values() for k in values}
    unknown = sorted(set(frame["key"].astype(str)) - shown)
    if unknown:
        raise ValueError(f"reproduction rows {unknown} belong to no caption; the claims' figures give the "
                         f"captions {sorted(FIGURE_ROWS)} (siloflow.captions.FIGURE_ROWS)")
    missing = sorted(set(FIGURE_ROWS) - set(descriptions))
    if missing:
        raise ValueError(f"no description for caption(s) {missing}")
    return {name: caption(descriptions[name], rows_for(frame, name)) for name in FIGURE_ROWS}


__all__ = ["FIGURE_ROWS", "figure_rows", "rows_for", "caption", "figure_captions"]

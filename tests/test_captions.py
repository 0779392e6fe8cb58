"""The report captions (siloflow.captions): each figure's caption, rendered as Snakemake renders
it (Jinja2, then docutils), shows the paper's value and ours for every claim of that figure."""
import html

import pytest

from conftest import ROOT

from siloflow.captions import FIGURE_ROWS, caption, figure_captions, rows_for
from siloflow.reproduction import read_frame

# Snakemake renders captions with the docutils call it makes itself (writer_name)
pytestmark = pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")


def render(text: str) -> str:
    """Caption text -> HTML as Snakemake's report does; a docutils warning is an error."""
    import jinja2
    from docutils.core import publish_parts
    rst = jinja2.Environment().from_string(text).render()
    return publish_parts(rst, writer_name="html", settings_overrides={"report_level": 2, "halt_level": 2})["body"]


@pytest.fixture(scope="module")
def shipped():
    frame = read_frame(ROOT / "reference/default_campaign/reproduction.csv")
    descriptions = {n: (ROOT / f"workflow/report/{n}.rst").read_text() for n in FIGURE_ROWS}
    return frame, figure_captions(frame, descriptions)


def test_each_caption_holds_its_claims_with_ours_beside_the_papers(shipped):
    """Every claim of the shipped table appears in the caption of its figure(s), with the
    paper's value, the default campaign's and the ten points' values and the verdict."""
    frame, captions = shipped
    shown = set()
    for name, text in captions.items():
        page = html.unescape(render(text))
        assert page.startswith("<p>" + (ROOT / f"workflow/report/{name}.rst").read_text().split(":")[0])
        rows = rows_for(frame, name)
        for r in rows.itertuples():
            for value in (r.claim, r.paper, r.campaign, r.points, r.verdict):
                assert value in page, (name, value)
            shown.add(r.Index)
    assert shown == set(frame.index)
    assert "8.524" in captions["fig7"] and "rule: value, joint" in captions["fig7"]


def test_a_claim_on_no_captioned_figure_is_an_error(shipped):
    frame, _ = shipped
    moved = frame.copy()
    moved.loc[moved.index[0], "key"] = "unknown_claim"
    with pytest.raises(ValueError, match=r"rows \['unknown_claim'\] belong to no caption"):
        figure_captions(moved, {n: "x" for n in FIGURE_ROWS})


def test_markup_in_a_claim_is_shown_as_text():
    """Asterisks, bars, backquotes, a trailing underscore and Jinja braces in a row stay text."""
    import pandas as pd
    row = dict(key="w_rises", claim="W_ on *both* |cases| `x`", figure="2", paper="{{ 1 }}", rule="-", campaign="2 +- 1",
               points="-", verdict="campaign: agrees", reason="r_e_ and *d_32* |x| `y`")
    page = html.unescape(render(caption("Fig. 2: W.", pd.DataFrame([row]))))
    assert "W_ on *both* |cases| `x`" in page and "{{ 1 }}" in page
    assert "r_e_ and *d_32* |x| `y`" in page                     # outside the bold claim too

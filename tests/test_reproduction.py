"""The reproduction table (siloflow.reproduction): its Eq. 8 expectations are Eq. 8's, its
window refits are the constants' fit, its Markdown survives the CSV, a CSV of another kind is
refused in one line, and the README's table is the shipped one."""
import math

import pytest

from conftest import ROOT

from siloflow.paper_points import read_reference
from siloflow.reproduction import (COLUMNS, column_from_datasets, markdown_table, phi_exponent_windows, read_frame,
                                   reproduction_frame)


@pytest.fixture(scope="module")
def ten_points():
    """The shipped ten points' seed 1 as the ten points' column."""
    points = read_reference(ROOT / "reference/paper_points")
    datasets = {c: points.datasets[c].sel(seed=[1]) for c in ("A", "B")}
    col = column_from_datasets("ten points", datasets, "reference/paper_points/points.csv")
    return points._replace(table=points.table[points.table.seed == 1], datasets=datasets), col


def _row(frame, key):
    (row,) = [r for r in frame.itertuples() if r.key == key]
    return row


def test_fine_over_coarse_ratio_is_held_to_eq8_at_the_same_orifice(ten_points):
    """W(1) / W(0) of case A is compared with Eq. 8's ratio at R = 15 mm, written out here:
    (1 - exp(-R / (r_f alpha))) / (1 - exp(-R / (r_c alpha))) with the paper's alpha; the value
    is the ratio of the two runs' W."""
    points, col = ten_points
    row = _row(reproduction_frame(None, col), "w_ratio")
    expected = (1 - math.exp(-15 / 8.524)) / (1 - math.exp(-10 / 8.524))
    assert f"Eq. 8: {expected:.3f}" in row.points
    t = points.table[points.table.group == "A"]
    ratio = float(t[t.chi_f == 1].W.iloc[0] / t[t.chi_f == 0].W.iloc[0])
    assert row.points_value == pytest.approx(ratio)
    assert row.campaign == "-" and row.verdict.startswith("ten points: ")


def test_window_refits_reproduce_the_constants_fit_inside_the_edge(ten_points):
    """The 'edge' window is the constants' own fit (the column's 1/nu); the exponent moves with
    the window by more than its error at chi_f = 0.5 (r < 0.8 R against r < 0.9 R)."""
    points, col = ten_points
    w = phi_exponent_windows(points.datasets["A"])
    t = col.runs[col.runs.case == "A"].set_index("chi_f")
    edge = w[w.window == "edge"].set_index("chi_f")
    for chi in t.index:
        assert edge.inv_nu[chi] == pytest.approx(t.inv_nu[chi], rel=1e-9)
    half = w[w.chi_f == 0.5].set_index("window")
    diff = half.inv_nu["0.9 R"] - half.inv_nu["0.8 R"]
    assert diff > 2 * math.hypot(half.inv_nu_err["0.9 R"], half.inv_nu_err["0.8 R"])


def test_markdown_survives_the_csv(ten_points, tmp_path):
    """markdown_table of the frame and of its CSV read back (as `siloflow reproduction-table`
    reads it) are the same text; every claim is one line with its rule, every reason one note,
    the paper's claims and the comparisons beyond it in two tables."""
    from siloflow.cli import main
    _, col = ten_points
    frame = reproduction_frame(col, col)
    path = tmp_path / "reproduction.csv"
    frame.to_csv(path, index=False)
    text = markdown_table(frame)
    assert markdown_table(read_frame(path)) == text
    rows = [line for line in text.splitlines() if line.startswith("| ") and not line.startswith("| claim |")]
    assert len(rows) == len(frame)
    assert sum(line.startswith("| claim | Fig. | paper | rule (tolerance) |") for line in text.splitlines()) == 2
    assert sum(line.startswith("[") for line in text.splitlines()) == (frame.reason != "").sum()
    assert main(["reproduction-table", str(path)]) == 0


def test_another_csv_is_refused_in_one_line(tmp_path, capsys):
    """`siloflow reproduction-table` given a points.csv: exit code 2, one line naming what is
    missing."""
    from siloflow.cli import main
    assert main(["reproduction-table", str(ROOT / "reference/paper_points/points.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "is not a reproduction table" in err[0] and "rule" in err[0]
    assert main(["reproduction-table", str(tmp_path / "missing.csv")]) == 2


def test_every_differs_names_its_evidence():
    """In the shipped table, each row that differs has a reason, and each reason names the file
    or the constant its numbers come from."""
    frame = read_frame(ROOT / "reference/default_campaign/reproduction.csv")
    assert list(frame.columns) == list(COLUMNS)
    differs = frame[frame.verdict.str.contains("differs")]
    assert len(differs) and (differs.reason != "").all()
    for r in differs.itertuples():
        assert any(w in r.reason for w in (".csv", "constants", "reference/")), (r.key, r.reason)
    assert (frame[~frame.verdict.str.contains("differs")].reason == "").all()


def test_readme_table_is_the_shipped_reproduction(capsys):
    """The README's reproduction table is `siloflow reproduction-table` of the shipped default
    campaign's reproduction.csv, line for line."""
    from siloflow.cli import main
    assert main(["reproduction-table", str(ROOT / "reference/default_campaign/reproduction.csv")]) == 0
    table = capsys.readouterr().out.splitlines()
    lines = (ROOT / "README.md").read_text().splitlines()
    assert table[0] in lines
    start = lines.index(table[0])
    assert lines[start:start + len(table)] == table


def test_shipped_default_campaign_is_the_default_config():
    """reference/default_campaign/ was made from config/config.yaml as it is (its copy there),
    and its reproduction table holds a verdict of the campaign for every claim it measures."""
    import yaml
    shipped = yaml.safe_load((ROOT / "reference/default_campaign/config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "config/config.yaml").read_text()), \
        "reference/default_campaign/ was made from another config: regenerate it"
    frame = read_frame(ROOT / "reference/default_campaign/reproduction.csv")
    measured = frame[frame.campaign != "-"]
    assert len(measured) >= 18 and measured.verdict.str.contains("campaign: ").all()

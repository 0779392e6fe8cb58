"""The reproduction table (siloflow.reproduction): its verdicts follow the numbers, its Eq. 8
expectations are Eq. 8's, its window refits are the constants' fit, and the README's table is
the shipped one."""
import math
import warnings

import pytest

from conftest import ROOT

from siloflow.constants import fit_all
from siloflow.paper_points import read_reference
from siloflow.reproduction import markdown_table, phi_exponent_windows, read_frame, reproduction_frame


@pytest.fixture(scope="module")
def ten_points():
    """The shipped ten points, and their profiles fitted as a campaign of one R per chi_f."""
    points = read_reference(ROOT / "reference/paper_points")
    datasets = {"A": points.datasets["A"], "B": points.datasets["B"]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        constants, per_run, _ = fit_all(datasets)
    return points, datasets, constants, per_run


def _row(frame, start):
    (row,) = [r for r in frame.itertuples() if r.claim.startswith(start)]
    return row


def test_verdicts_follow_the_numbers(ten_points):
    """The same ten points as campaign and as points give the same verdicts; moving the
    campaign's velocity exponent to 0.6 +- 0.01 turns its verdict to 'differs' (pull +10)."""
    points, datasets, constants, per_run = ten_points
    frame = reproduction_frame(constants, per_run, datasets, None, points.table, points.datasets)
    a = _row(frame, "exponent a of V(r)")
    assert "ten points: agrees" in a.verdict and "campaign: agrees" in a.verdict and a.reason == ""
    moved = dict(constants, velocity_exponent=dict(constants["velocity_exponent"], value=0.6, error=0.01))
    a = _row(reproduction_frame(moved, per_run, datasets, None, points.table, points.datasets), "exponent a of V(r)")
    assert "campaign: differs (pull +10.0, ratio 1.200)" in a.verdict
    assert a.reason.startswith("the ten points at the paper's scale agree")


def test_fine_over_coarse_ratio_is_held_to_eq8_at_the_same_orifice(ten_points):
    """W(1) / W(0) of case A is compared with Eq. 8's ratio at R = 15 mm, written out here:
    (1 - exp(-R / (r_f alpha))) / (1 - exp(-R / (r_c alpha))) with the paper's alpha."""
    points, datasets, constants, per_run = ten_points
    frame = reproduction_frame(constants, per_run, datasets, None, points.table, points.datasets)
    row = _row(frame, "W(chi_f = 1) / W(chi_f = 0)")
    expected = (1 - math.exp(-15 / 8.524)) / (1 - math.exp(-10 / 8.524))
    assert f"Eq. 8: {expected:.3f}" in row.points
    t = points.table[points.table.group == "A"]
    ratio = float(t[t.chi_f == 1].W.iloc[0] / t[t.chi_f == 0].W.iloc[0])
    assert row.points_value == pytest.approx(ratio)


def test_window_refits_reproduce_the_constants_fit_inside_the_edge(ten_points):
    """The 'edge' window is the constants' own fit (points.csv's 1/nu); the exponent moves with
    the window by more than its error at chi_f = 0.5 (r < 0.8 R against r < 0.9 R)."""
    points, *_ = ten_points
    w = phi_exponent_windows(points.datasets["A"])
    t = points.table[points.table.group == "A"].set_index("chi_f")
    edge = w[w.window == "edge"].set_index("chi_f")
    for chi in t.index:
        assert edge.inv_nu[chi] == pytest.approx(t.phi_exponent[chi], rel=1e-9)
    half = w[w.chi_f == 0.5].set_index("window")
    diff = half.inv_nu["0.9 R"] - half.inv_nu["0.8 R"]
    assert diff > 2 * math.hypot(half.inv_nu_err["0.9 R"], half.inv_nu_err["0.8 R"])


def test_markdown_survives_the_csv(ten_points, tmp_path):
    """markdown_table of the frame and of its CSV read back (as `siloflow reproduction-table`
    reads it) are the same text; every claim is one line, every reason one note."""
    from siloflow.cli import main
    points, datasets, constants, per_run = ten_points
    frame = reproduction_frame(constants, per_run, datasets, None, points.table, points.datasets)
    path = tmp_path / "reproduction.csv"
    frame.to_csv(path, index=False)
    text = markdown_table(frame)
    assert markdown_table(read_frame(path)) == text
    assert sum(line.startswith("| ") for line in text.splitlines()) == len(frame) + 1
    assert sum(line.startswith("[") for line in text.splitlines()) == (frame.reason != "").sum()
    assert main(["reproduction-table", str(path)]) == 0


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
    and its reproduction table holds a verdict for every claim the campaign measures."""
    import yaml
    shipped = yaml.safe_load((ROOT / "reference/default_campaign/config.yaml").read_text())
    assert shipped == yaml.safe_load((ROOT / "config/config.yaml").read_text()), \
        "reference/default_campaign/ was made from another config: regenerate it"
    frame = read_frame(ROOT / "reference/default_campaign/reproduction.csv")
    measured = frame[frame.campaign != "-"]
    assert len(measured) >= 15 and measured.verdict.str.contains("campaign: |not compared").all()

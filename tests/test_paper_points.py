"""The paper's ten simulations at its scale: the crossing-rate rule for the start-up transient,
the campaign config and its run table (siloflow.studies.paper_points_table), the workflow
target on a tiny config end to end, and the shipped reduction (reference/paper_points/)."""
import copy
import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from conftest import ROOT, copy_checkout, planned_jobs, snakemake
from siloflow.schedule import list_schedule
from siloflow.studies import paper_points_priorities, paper_points_table
from silodem.discharge import steady_window_start
from silodem.spec import DEFAULTS, SpecError, load_spec

CONFIG = yaml.safe_load((ROOT / "config/paper_points.yaml").read_text())
TINY = yaml.safe_load((ROOT / "config/paper_points_ci.yaml").read_text())


def _binned(rate, tau, rng, mass=1e-5):
    """Downward crossed mass and sum of squared masses per bin of tau [s] for Poisson
    crossings of grains of ``mass`` [kg] at rate(t) [1/s] (the bin-centre rate)."""
    t = (np.arange(rate.size) + 0.5) * tau
    n = rng.poisson(rate * tau)
    return n * mass, n * mass**2, t


@pytest.mark.parametrize("shape", ["ramp", "exponential"])
@pytest.mark.parametrize("steady_rate", [3e3, 3e4])
def test_steady_window_opens_once_the_rate_stopped_rising(shape, steady_rate):
    """Poisson crossings at a rate rising to its steady value (linearly over 0.1 s, or as
    1 - exp(-t / 30 ms)), bins of 20 ms, 300 realisations: the window never opens while the
    rate is below 85 % of its steady value (the rule's resolution: the earlier interval holds
    >= 400 crossings), opens after the ramp's end for a ramp, and in 95 % of the realisations
    within three bins of the earliest time the counting allows;
    a steady rate opens it within three bins of the first bin count with 400 crossings in the
    earlier quarter;
    zero flow (a clog) never does."""
    tau, rng = 0.02, np.random.default_rng(0)
    t = (np.arange(80) + 0.5) * tau
    rate = steady_rate * (np.clip(t / 0.1, 0, 1) if shape == "ramp" else 1 - np.exp(-t / 0.03))
    starts = []
    for _ in range(300):
        m, m2, _ = _binned(rate, tau, rng)
        j = steady_window_start(m, m2)
        assert j is not None
        starts.append(j * tau)
    starts = np.array(starts)
    level = np.interp(starts, t, rate) / steady_rate
    assert level.min() >= 0.85
    if shape == "ramp":
        assert starts.min() >= 0.1
    # the earliest the counting allows: the quarter [k/4, k/2) holds 400 crossings when
    # k tau = 1600 / rate, i.e. the window opens at 800 / rate; 0.15 s: the end of either rise
    earliest = max(800 / steady_rate, 0.15)
    assert np.percentile(starts, 95) <= earliest + 0.06 and starts.max() <= earliest + 0.2
    m, m2, _ = _binned(np.full(80, steady_rate), tau, rng)
    k = next(k for k in range(4, 81) if m[k // 4:k // 2].sum() ** 2 / m2[k // 4:k // 2].sum() >= 400)
    assert k // 2 <= steady_window_start(m, m2) <= k // 2 + 3
    assert steady_window_start(np.zeros(80), np.zeros(80)) is None
    assert steady_window_start(m, m2, start=40) >= 20


def test_rate_rule_spec_errors():
    base = {"case": "A", "chi_f": 0.5, "silo_radius": 0.012, "fill_height": 0.02, "orifice_radius": 0.005}
    with pytest.raises(SpecError, match="only one of 'discharge.transient_time' and 'discharge.transient_rate_bin'"):
        load_spec(base, ["discharge.transient_time=0.1", "discharge.transient_rate_bin=0.01"])
    with pytest.raises(SpecError, match="transient_rate_bin"):
        load_spec(base, ["discharge.transient_rate_bin=-0.01"])


def test_fill_inserts_looser_where_random_addition_jams(monkeypatch):
    """Where random sequential addition cannot place every grain at fill.insert_packing_fraction
    (case A, chi_f = 0.75 at the paper's scale: 98.4 % placed), the fill inserts at 5 % lower
    fractions until it can, and records the one used; a spec whose grains place at once keeps
    its own value."""
    from silodem import filling

    spec = load_spec({"case": "A", "chi_f": 0.5, "silo_radius": 0.008, "fill_height": 0.012,
                      "orifice_radius": 0.004})
    real, tops = filling.random_fill, []

    def jams_twice(radii, rs, z_top, rng, **kw):
        tops.append(z_top)
        if len(tops) <= 2:
            raise RuntimeError("could place only ... (simulated jam)")
        return real(radii, rs, z_top, rng, **kw)

    monkeypatch.setattr(filling, "random_fill", jams_twice)
    fill = filling.make_fill(spec)
    assert fill.insert_packing_fraction == pytest.approx(0.3 * 0.95**2)
    assert tops[1] / tops[0] == pytest.approx(1 / 0.95, rel=0.01) and tops[2] > tops[1]
    monkeypatch.setattr(filling, "random_fill", real)
    assert filling.make_fill(spec).insert_packing_fraction == 0.3


def test_config_holds_the_paper_s_ten_simulations():
    """config/paper_points.yaml: case A at R = 15 mm and case B at R = 75 mm, the paper's five
    chi_f each; the silo from N_f = 1.2e5 fine grains at four silo diameters (R_S =
    (N_f r_f^3 / (6 phi))^(1/3), phi = 0.6), so that case A's pure-fine run holds 1.2e5 grains
    in a fill of four diameters; at least 5000 steady crossings per run; the extra runs of
    case B share its spec but their own keys."""
    rows = paper_points_table(CONFIG)
    ten = [r for r in rows if r["group"] in ("A", "B") and r["seed"] == CONFIG["seeds"][0]]
    assert sorted((r["group"], r["chi_f"]) for r in ten) == sorted(
        [("A", c) for c in (0.0, 0.25, 0.5, 0.75, 1.0)] + [("B", c) for c in (0.0, 0.02, 0.06, 0.16, 1.0)])
    for r in ten:
        spec = load_spec(r["spec"])
        assert spec["orifice_radius"] == {"A": 0.015, "B": 0.075}[r["group"]]
        silo = (1.2e5 * spec["r_fine"] ** 3 / (6 * 0.6)) ** (1 / 3)
        assert spec["silo_radius"] == pytest.approx(silo, rel=0.005)
        assert spec["discharge"]["steady_crossings"] >= 5000
    a1 = load_spec(next(r["spec"] for r in rows if r["name"] == "A_chi1_s1"))
    assert a1.derived["n_particles"] == pytest.approx(1.2e5, rel=0.01)
    assert a1["fill_height"] == pytest.approx(4 * 2 * a1["silo_radius"], rel=0.001)
    # case B's ten-point grains are stiffened so that k_n d / (m g) of its coarse grains is
    # case A's; the paper's own contact (silodem.spec.DEFAULTS) runs beside them as B_soft*
    stiff = load_spec(next(r["spec"] for r in rows if r["name"] == "B_chi0.16_s1"))
    soft = load_spec(next(r["spec"] for r in rows if r["group"] == "B_soft"))
    assert {k: soft["contact"][k] for k in DEFAULTS["contact"]} == DEFAULTS["contact"]
    m_c = stiff["density"] * 4 / 3 * math.pi * stiff["r_coarse"] ** 3
    a0 = load_spec(next(r["spec"] for r in rows if r["name"] == "A_chi0_s1"))
    m_a = a0["density"] * 4 / 3 * math.pi * a0["r_coarse"] ** 3
    assert stiff["contact"]["kn"] * 2 * stiff["r_coarse"] / m_c == pytest.approx(
        a0["contact"]["kn"] * 2 * a0["r_coarse"] / m_a, rel=0.001)
    assert stiff["contact"]["kt"] == pytest.approx(2 / 7 * stiff["contact"]["kn"], rel=1e-6)
    ratio = math.sqrt(stiff["contact"]["kn"] / soft["contact"]["kn"])
    for k in ("gamma_n", "gamma_t"):
        assert stiff["contact"][k] == pytest.approx(soft["contact"][k] * ratio, rel=0.001)
    # and differ from the paper's contact otherwise only by the guard and the fill: the stiff
    # grains settle at 1e-2 m g r and pour at t_c / 25, the soft ones at the defaults
    assert {k: v for k, v in stiff.values.items() if k not in ("contact", "checks", "fill")} == \
        {k: v for k, v in soft.values.items() if k not in ("contact", "checks", "fill")}
    levers = ("ke_threshold", "dt_fraction")
    assert {k: stiff["fill"][k] for k in levers} == {"ke_threshold": 1.0e-2, "dt_fraction": 0.04}
    assert {k: soft["fill"][k] for k in levers} == {k: DEFAULTS["fill"][k] for k in levers}
    assert {k: v for k, v in stiff["fill"].items() if k not in levers} == \
        {k: v for k, v in soft["fill"].items() if k not in levers}
    # every case-B point but the fill-height ones fills to the same height
    heights = {r["group"]: r["spec"]["fill_height"] for r in rows if r["point"] == "B"}
    assert heights.pop("B_fill_high") > 2 * 1.2 * stiff["silo_radius"] > heights.pop("B_soft_fill_low")
    assert set(heights.values()) == {stiff["fill_height"]}


def test_an_extra_runs_only_its_own_seeds():
    """An extra with ``seeds: [1]`` in a config of seeds 1 and 2 runs at seed 1 alone; a seed
    the config does not have is refused, naming the extra."""
    cfg = dict(CONFIG, seeds=[1, 2])
    cfg["extra"] = {g: dict(x, seeds=[1]) for g, x in CONFIG["extra"].items()}
    names = [r["name"] for r in paper_points_table(cfg)]
    assert sum(n.endswith("_s2") for n in names) == 10 and sum(n.endswith("_s1") for n in names) == 14
    bad = dict(cfg, extra={"B_soft": dict(CONFIG["extra"]["B_soft"], seeds=[3])})
    with pytest.raises(ValueError, match="extra 'B_soft' has seeds \\[3\\]"):
        paper_points_table(bad)


def test_paper_points_table_names_bad_entries():
    rows = paper_points_table(TINY)
    assert [r["name"] for r in rows] == ["A_chi0_s1", "A_chi1_s1", "B_chi1_s1", "A_low_fill_chi1_s1"]
    low = next(r for r in rows if r["group"] == "A_low_fill")
    assert low["point"] == "A" and low["spec"]["fill_height"] == 0.018
    assert low["spec"]["orifice_radius"] == TINY["points"]["A"]["spec"]["orifice_radius"]
    bad = copy.deepcopy(TINY)
    bad["extra"]["A_low_fill"]["point"] = "C"
    with pytest.raises(ValueError, match="extra 'A_low_fill' names point 'C'"):
        paper_points_table(bad)
    bad = copy.deepcopy(TINY)
    bad["points"]["B"]["spec"]["silo_radius"] = -1
    with pytest.raises(ValueError, match=r"paper points 'B', chi_f = 1.0: 'silo_radius'"):
        paper_points_table(bad)


def test_dry_run_plans_the_ten_points(tmp_path):
    """`paper_points` plans every run of the config, its fill and the tables;
    `paper_points_ten` the ten points' fills and runs alone (no extra, no table)."""
    work = copy_checkout(tmp_path)
    stats = planned_jobs(work, "paper_points")
    n = len(paper_points_table(CONFIG))
    assert stats["paper_points_run"] == n and stats["paper_points_fill"] == n
    assert stats["paper_points_table"] == 1
    stats = planned_jobs(work, "paper_points_ten")
    ten = 10 * len(CONFIG["seeds"])
    assert stats["paper_points_run"] == ten and stats["paper_points_fill"] == ten
    assert "paper_points_table" not in stats


def test_priorities_put_the_longest_chains_first():
    """paper_points_priorities on the shipped config: every case-A run (35,000-120,000 grains
    at t_c / 50 of glass) before every case-B run, case A by grain count; the paper's soft k_n
    (17 times longer steps) after the stiff case-B runs; one rank per run."""
    rows = paper_points_table(yaml.safe_load((ROOT / "config/paper_points.yaml").read_text()))
    prio = paper_points_priorities(rows)
    assert sorted(prio.values()) == list(range(len(rows)))
    order = sorted(prio, key=prio.get, reverse=True)
    n = len(CONFIG["seeds"])
    assert [name.rsplit("_s", 1)[0] for name in order[:5 * n]] == [f"A_chi{c}" for c in ("1", "0.75", "0.5", "0.25", "0")
                                                                   for _ in range(n)]
    soft = [n for n in order if n.startswith("B_soft")]
    assert order[-len(soft):] == soft and len(soft) == 3


def test_list_schedule_runs_the_ready_job_of_highest_priority():
    """siloflow.schedule.list_schedule (benchmarks/paper_points_schedule.py): on one core the
    makespan is the sum of the costs; on two, a free core takes the ready job of highest
    priority, so the same three jobs end after 10 s in one order and 15 s in the other; a
    discharge waits for its fill while a lower-priority job uses the other core; bad jobs and
    core counts raise ValueError naming them."""
    jobs = {"a": (5.0, 0, None), "b": (5.0, 1, None), "c": (10.0, 2, None)}
    assert list_schedule(jobs, 1)[0] == 20.0
    makespan, times = list_schedule(jobs, 2)
    assert makespan == 10.0 and times == {"c": (0.0, 10.0), "b": (0.0, 5.0), "a": (5.0, 10.0)}
    flipped = {n: (c, -p, b) for n, (c, p, b) in jobs.items()}
    assert list_schedule(flipped, 2)[0] == 15.0
    chain = {"fill": (2.0, 5, None), "run": (8.0, 5, "fill"), "other": (9.0, 1, None)}
    makespan, times = list_schedule(chain, 2)
    assert times["other"] == (0.0, 9.0) and times["run"] == (2.0, 10.0) and makespan == 10.0
    assert list_schedule(chain, 3)[0] == 10.0
    # a core freed while the fill still runs does not start its discharge
    makespan, times = list_schedule({"fill": (5.0, 5, None), "run": (1.0, 5, "fill"), "other": (1.0, 1, None)}, 2)
    assert times["run"] == (5.0, 6.0) and makespan == 6.0
    with pytest.raises(ValueError, match="'run' waits for 'nothing'"):
        list_schedule({"run": (1.0, 0, "nothing")}, 2)
    with pytest.raises(ValueError, match="wait for each other"):
        list_schedule({"x": (1.0, 0, "y"), "y": (1.0, 0, "x")}, 2)
    with pytest.raises(ValueError, match="cores = 0"):
        list_schedule(jobs, 0)


@pytest.mark.slow
def test_tiny_campaign_end_to_end(tmp_path):
    """`snakemake paper_points` with config/paper_points_ci.yaml on a fresh copy: every run
    opens its steady window by the crossing-rate rule (a multiple of the bin, two bins at
    least after the orifice opened); points.csv holds one row per run with its grains, W
    equal to the run file's own flow rate, Omega phi_c = W / (rho pi sqrt(g) R^2.5) and the
    jobs' seconds of their benchmark files; comparison.csv sets the paper's values beside
    them; one profile dataset per group; CSVs carry provenance; the figures overlay the
    points of the results folder."""
    from silodem.summary import flow_rate
    from siloflow import figures
    from siloflow.paper_points import read_reference

    work = copy_checkout(tmp_path)
    res = snakemake("--cores", "2", "paper_points", "--config", "paper_points_config=config/paper_points_ci.yaml",
                    cwd=work, timeout=1200)
    assert res.returncode == 0, res.stderr[-4000:]
    out = work / TINY["results_dir"]
    specs = {r["name"]: load_spec(r["spec"]) for r in paper_points_table(TINY)}
    points = pd.read_csv(out / "points.csv", comment="#")
    assert list(points.name) == [r["name"] for r in paper_points_table(TINY)]
    for _, p in points.iterrows():
        with xr.open_dataset(out / "runs" / f"{p['name']}.nc") as run:
            a = run.attrs
            tau = yaml.safe_load(a["spec_yaml"])["discharge"]["transient_rate_bin"]
            assert a["steady_start_rule"].startswith("crossing rate stopped rising")
            assert a["steady_start_s"] >= 2 * tau and (a["steady_start_s"] / tau) == pytest.approx(
                round(a["steady_start_s"] / tau), abs=1e-9)
            sel = (run.direction.values < 0) & (run.crossing_time.values >= a["steady_start_s"])
            assert a["steady_crossings"] == sel.sum() >= TINY["run"]["discharge"]["steady_crossings"]
            W, _, _ = flow_rate(run.crossing_time.values[sel], run.mass.values[sel], a["steady_start_s"],
                                a["steady_end_s"], TINY["analysis"]["blocks"])
        assert p.W == pytest.approx(W, rel=1e-9)
        assert p.omega_phi_c == pytest.approx(p.W / (p.rho * math.pi * math.sqrt(9.81) * p.R ** 2.5), rel=1e-6)
        assert p.n_particles == specs[p["name"]].derived["n_particles"]
        fill_bench = pd.read_csv(out / "benchmarks" / "fill" / f"{p['name']}.tsv", sep="\t")
        run_bench = pd.read_csv(out / "benchmarks" / "run" / f"{p['name']}.tsv", sep="\t")
        assert (p.fill_job_cpu_s, p.run_job_wall_s) == (fill_bench.cpu_time[0], run_bench.s[0])
        assert 0 < p.fill_overlap_mean < p.fill_overlap_p99 <= p.fill_overlap_max < 0.5
    comp = pd.read_csv(out / "comparison.csv", comment="#")
    w = comp[comp.quantity == "W_over_eq8"].set_index("name")
    assert set(w.index) == set(points.name)
    assert np.allclose(w.loc[points.name, "value"].to_numpy(), points.W_over_eq8.to_numpy())
    assert set(comp[comp.quantity == "vc_scaled"].paper) == {1.0}
    ratio = comp[comp.quantity == "W_ratio_fine_over_coarse"]
    assert list(ratio.group) == ["A"]
    a_pts = points[points.group == "A"].set_index("chi_f")
    assert ratio.value.iloc[0] == pytest.approx(a_pts.W[1.0] / a_pts.W[0.0])
    for g in ("A", "B", "A_low_fill"):
        with xr.open_dataset(out / f"points_{g}.nc") as ds:
            assert "V" in ds and "phi" in ds and ds.sizes["chi_f"] == len(points[points.group == g])
            assert "analysis_git_revision" in ds.attrs
    head = (out / "points.csv").read_text()
    assert head.startswith("# silodem_version:") and "\n# machine: " in head and "\n# created: 20" in head
    pp = read_reference(out)
    fig = figures.fig7(tmp_path / "fig7.pdf", None, {}, paper_points=pp)
    stars = [ln for ax in fig.axes for ln in ax.lines if ln.get_marker() == "*"]
    drawn = np.sort(np.concatenate([ln.get_ydata() for ln in stars if len(ln.get_xdata()) and
                                    ln.axes.get_xlabel().startswith("$R'")]))
    assert np.allclose(drawn, np.sort(points[points.group.isin(["A", "B"])].omega_phi_c))


REF = ROOT / "reference/paper_points"


def test_shipped_reduction_structure_and_provenance():
    """reference/paper_points/: one row per run of config/paper_points.yaml (its copy there,
    the config that made them, is the config as it is now), every run completed with >= 5000
    steady crossings; W, Omega phi_c and the profile fits finite with positive errors; the comparison holds every run and
    both W(1) / W(0); the profile datasets and CSVs carry their provenance (git revision);
    the README states the machine, the date and the cost."""
    from siloflow.paper_points import comparison_frame, read_reference

    shipped_config = yaml.safe_load((REF / "config.yaml").read_text())
    assert shipped_config == CONFIG, "reference/paper_points/ was made from another config: regenerate it"
    names = [r["name"] for r in paper_points_table(shipped_config)]
    points, datasets = read_reference(REF)
    assert list(points.name) == names
    assert set(points.status) == {"completed"} and (points.steady_crossings >= 5000).all()
    for q in ("W", "omega_phi_c", "W_over_eq8", "vc_scaled", "velocity_exponent", "phi_exponent", "phi_B"):
        assert np.isfinite(points[q]).all() and (points[q + "_err"] > 0).all(), q
    assert (points.fill_overlap_max > 0).all() and (points[points.case == "A"].fill_overlap_max < 0.1).all()
    mixed = points[(points.chi_f > 0) & (points.chi_f < 1)]
    assert np.isfinite(mixed.fine_fraction_ratio).all()
    comp = pd.read_csv(REF / "comparison.csv", comment="#")
    pd.testing.assert_frame_equal(comp, comparison_frame(points), check_dtype=False)
    assert set(comp[comp.quantity == "W_ratio_fine_over_coarse"].group) == {"A", "B"}
    for g, ds in datasets.items():
        assert ds.sizes["chi_f"] == 5 and ds.sizes["R"] == 1 and "analysis_git_revision" in ds.attrs
    head = (REF / "points.csv").read_text().splitlines()[:8]
    assert any(line.startswith("# git_revision: ") and len(line) > 20 for line in head)


def test_shipped_case_B_grains_and_provenance():
    """reference/paper_points/: machine and date on top of the table; one profile dataset per
    group of the config; and the reason for stiffening case B's grains, in its data: the
    stiff fills overlap by less than 0.05 of the smaller radius and pack below random close
    packing, the paper's k_n by more than 0.2 and, at the ten points' fill height, above it
    (phi_B > 0.64)."""
    from siloflow.io import read_table

    points = read_table(REF / "points.csv")
    head = (REF / "points.csv").read_text()
    for key in ("git_revision", "config", "machine", "created"):
        assert f"\n# {key}: " in head, key
    for group, rows in points.groupby("group"):
        with xr.open_dataset(REF / f"points_{group}.nc") as ds:
            assert ds.sizes["chi_f"] == rows.chi_f.nunique() and ds.sizes["seed"] == rows.seed.nunique()
            assert "analysis_git_revision" in ds.attrs
    b = points[points.case == "B"]
    assert len(b[b.seed == 1]) == 9
    soft = b.group.str.startswith("B_soft")
    assert (b[~soft].fill_overlap_max < 0.05).all() and (b[~soft].phi_B < 0.62).all()
    assert (b[soft].fill_overlap_max > 0.2).all()
    assert (b[soft & (b.fill_height > 0.15)].phi_B > 0.64).all()


def test_results_page_point_by_point_table_is_the_shipped_reduction(capsys):
    """docs/results.md's point-by-point table is `siloflow points-table` of the shipped
    points.csv, line for line, so its numbers cannot drift from the data."""
    from siloflow.cli import main

    assert main(["points-table", str(REF / "points.csv")]) == 0
    table = capsys.readouterr().out.splitlines()
    assert len(table) == 2 + len(paper_points_table(CONFIG))
    page = (ROOT / "docs/results.md").read_text().splitlines()
    assert table[0] in page, "docs/results.md has no point-by-point table"
    start = page.index(table[0])
    assert page[start:start + len(table)] == table


def test_figures_overlay_the_shipped_points(tmp_path):
    """Figs. 2, 5-8 build from the shipped reduction alone; Fig. 7's stars are the ten points'
    Omega phi_c, Fig. 2's their W and Fig. 8's their W / (rho sqrt(g) r_e^(5/2)) against R / r_e."""
    from siloflow import figures
    from siloflow.paper_points import read_reference

    pp = read_reference(REF)
    ten = pp[0][pp[0].group.isin(["A", "B"])]

    def stars(fig, label_start, axis="x"):
        return [ln for ax in fig.axes if getattr(ax, f"get_{axis}label")().startswith(label_start)
                for ln in ax.lines if ln.get_marker() == "*"]
    fig = figures.fig7(tmp_path / "fig7.pdf", None, {}, paper_points=pp)
    ys = [ln.get_ydata() for ln in stars(fig, "$R'")]
    assert np.allclose(np.sort(np.concatenate(ys)), np.sort(ten.omega_phi_c))
    fig = figures.fig2(tmp_path / "fig2.pdf", {"A": None, "B": None}, paper_points=pp)
    ys = [ln.get_ydata() for ln in stars(fig, "$W$", axis="y")]       # the seeds' mean of each point
    assert np.allclose(np.sort(np.concatenate(ys)), np.sort(ten.groupby(["group", "chi_f"]).W.mean()), rtol=0.01)
    fig = figures.fig8(tmp_path / "fig8.pdf", None, {}, paper_points=pp)
    xy = np.concatenate([np.column_stack(ln.get_data()) for ln in fig.axes[0].lines if ln.get_marker() == "*"])
    want = np.column_stack([ten.R / ten.r_e, ten.W / (ten.rho * math.sqrt(9.81) * ten.r_e**2.5)])
    assert np.allclose(xy[np.lexsort(xy.T[::-1])], want[np.lexsort(want.T[::-1])])
    for name in ("fig5", "fig6"):
        getattr(figures, name)(tmp_path / f"{name}.pdf", {}, {}, paper_points=pp)


def _points(w, w_err, group="A"):
    """A points table of three runs: W and its error as given, every other compared quantity
    the same in every table (so that its differences vanish)."""
    from siloflow.paper_points import COMPARED

    t = pd.DataFrame({"name": ["r0", "r1", "r2"], "group": [group, group, "B"], "W": w, "W_err": w_err})
    for q in COMPARED[1:]:
        t[q], t[q + "_err"] = 0.5, 0.01
    return t


def test_protocol_comparison_pulls_and_mean_relative_difference():
    """Run by run: difference, pull over the combined error, relative difference; per
    quantity the mean relative difference, its error and chi^2 per run; a group filter;
    tables without a common run are refused."""
    from siloflow.paper_points import protocol_comparison

    new, old = _points([1.03, 0.97, 1.0], [0.01, 0.01, 0.02]), _points([1.0, 1.0, 1.0], [0.01, 0.01, 0.0])
    t = protocol_comparison(new, old)
    w = t[t.quantity == "W"].set_index("name")
    assert w.loc["r0", "pull"] == pytest.approx(0.03 / math.sqrt(2e-4))
    assert w.loc["r1", "relative_difference"] == pytest.approx(-0.03)
    assert w.loc["r2", "pull"] == 0.0
    assert w.loc["all", "relative_difference"] == pytest.approx(0.0, abs=1e-12)
    assert w.loc["all", "chi2_per_run"] == pytest.approx((2 * 0.03**2 / 2e-4) / 3)
    # (a / b) x hypot(e_a / a, e_b / b) = hypot(e_a, (a / b) e_b) / b per run
    var = (1e-4 + 1.03**2 * 1e-4) + (1e-4 + 0.97**2 * 1e-4) + 4e-4
    assert w.loc["all", "relative_error"] == pytest.approx(math.sqrt(var) / 3, rel=1e-9)
    phi = t[(t.quantity == "phi_B") & (t.name == "all")].iloc[0]
    assert phi.relative_difference == 0.0 and phi.chi2_per_run == 0.0
    only_a = protocol_comparison(new, old, groups=["A"])
    assert set(only_a[only_a.quantity == "W"].name) == {"r0", "r1", "all"}
    with pytest.raises(ValueError, match="share no run name"):
        protocol_comparison(new, old.assign(name=["x", "y", "z"]))


def test_compare_points_command_writes_the_table_with_both_provenances(tmp_path, capsys):
    from siloflow.cli import main

    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    for path, w, rev in ((a, [1.03, 0.97, 1.0], "aaa"), (b, [1.0, 1.0, 1.0], "bbb")):
        path.write_text(f"# git_revision: {rev}\n" + _points(w, [0.01] * 3).to_csv(index=False))
    out = tmp_path / "cmp.csv"
    assert main(["compare-points", str(a), str(b), "--groups", "A", "--out", str(out)]) == 0
    assert "relative_difference" in capsys.readouterr().out
    text = out.read_text()
    assert "# points_git_revision: aaa" in text and "# baseline_git_revision: bbb" in text and "# groups: A" in text
    table = pd.read_csv(out, comment="#")
    assert set(table.name) == {"r0", "r1", "all"}
    assert main(["compare-points", str(a), str(tmp_path / "missing.csv")]) == 2
    assert "siloflow: error: compare-points" in capsys.readouterr().err


def test_merge_points_joins_seeds_and_refuses_a_run_twice(tmp_path, capsys):
    """`siloflow merge-points`: a second seed's reduction (here seed 1's ten points relabelled
    as seed 2) joins the first along seed, rows in the folders' order, the config recorded; the
    same reduction twice is refused in one line naming the runs (exit code 2)."""
    from silodem.provenance import write_csv_atomic
    from siloflow.cli import main
    from siloflow.io import provenance_lines, read_table

    first = tmp_path / "s1"
    first.mkdir()
    t = read_table(REF / "points.csv")
    one = t[(t.seed == 1) & t.group.isin(["A", "B"])]
    write_csv_atomic(one, first / "points.csv", {"seeds": [1]})
    second = tmp_path / "s2"
    second.mkdir()
    write_csv_atomic(one.assign(seed=2, name=one.name.str.replace("_s1", "_s2")), second / "points.csv", {"seeds": [1]})
    for g in ("A", "B"):
        with xr.open_dataset(REF / f"points_{g}.nc") as ds:
            s1 = ds.sel(seed=[1]).load()
        s1.to_netcdf(first / f"points_{g}.nc")
        s1.assign_coords(seed=[2]).to_netcdf(second / f"points_{g}.nc")
    out = tmp_path / "out"
    assert main(["merge-points", str(out), str(first), str(second), "--config", str(ROOT / "config/paper_points.yaml")]) == 0
    merged = read_table(out / "points.csv")
    assert list(merged.name) == list(one.name) + [n.replace("_s1", "_s2") for n in one.name]
    with xr.open_dataset(out / "points_A.nc") as ds:
        assert list(ds.seed.values) == [1, 2]
        np.testing.assert_array_equal(ds.W.sel(seed=1).values, ds.W.sel(seed=2).values)
    assert '"seeds": [1, 2]' in provenance_lines(out / "points.csv")["config"]
    capsys.readouterr()
    assert main(["merge-points", str(tmp_path / "bad"), str(first), str(first)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "in more than one of the reductions" in err[0]

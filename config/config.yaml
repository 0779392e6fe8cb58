# Default campaign: `snakemake --cores 2` (README: Campaigns, what it costs on 2 cores;
# docs/results.md: what it reduces against the paper).  Both cases, the paper's five chi_f
# each, orifice radii spanning R' = R / r_e from 4 to 15 (Figs. 4, 7, 8).
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm
    silo_radius: 0.027        # m (paper: larger; >= 2.1 R here)
    fill_height: 0.035        # m (3,400-11,500 grains; paper: >= 4 silo diameters)
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    orifice_radius: [0.0065, 0.0085, 0.0105, 0.0125]
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm
    silo_radius: 0.25
    fill_height: 0.1          # m (1,400 grains for chi_f = 0 to 22,500 for chi_f = 1; taller
                              # fills of these soft heavy grains overlap > r_f/2 at the floor)
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    # R <= 75 mm keeps the orifice diameter below 1.5 fill heights; at R = 100 mm (D = 2 H)
    # the outlet velocity profile flattened (a shallow bed, not a silo flow)
    orifice_radius: [0.05, 0.0625, 0.075]
    run:
      discharge: {transient_time: 0.15, max_time: 5.0}   # heavier, larger grains: slower
      # The paper's k_n = 2000 N/m is soft for these grains (k_n d / (m g) ~ 60 for coarse):
      # a fine grain pressed by coarse ones against the floor or near the orifice overlaps by
      # up to 0.55-0.65 r_f (measured), so the blow-up guard is raised for case B only.
      checks: {max_overlap_fraction: 0.8}
seeds: [1]
threads_per_simulation: 1
run:                          # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  discharge: {transient_time: 0.05, steady_crossings: 1500, max_time: 1.2, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
engine:
  impact_speed: 0.5
  impact_dt_fraction: 0.02  # time step / contact time of the contact-property impacts only
checks:
  # The paper's qualitative claims, checked by check_constants.  A campaign's own file given
  # with --configfile keeps them unless it has a checks: block of its own, which replaces
  # this one whole (config/ci.yaml: the claims and the CI campaign's regression bands).
  claims:
    w_increases_with_chi_f: true      # Fig. 2: more fines, more flow
    max_velocity_spread: 0.30         # scaled centre velocity across chi_f (paper: < 1 %, 7 %);
                                      # CI seeds: A 0.025-0.043, B 0.027-0.18
    fine_fraction_max_pull: 4.0       # fine fraction per annulus = bulk (no segregation), inside
    fine_fraction_cases: [A]          # r = R - r_c; the paper's claim (Fig. 6a) is for case A: in
                                      # case B the rim band where coarse centres cannot cross is
                                      # up to 44 % of the orifice, and the interior is depleted
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000
# The paper's ten simulations at its scale (config/paper_points.yaml), overlaid on Figs. 2,
# 5-8 and compared point by point in results/constants/paper_points.csv: the shipped
# reduction (rebuild it with `snakemake --cores 2 paper_points` and point this key at
# results/paper_points to use your own), or null for none.
paper_points_reference: reference/paper_points
# The relative seed scatter that the reproduction table (results/reproduction.csv) adds to a
# single seed's block errors: the CI campaign's eight seeds (reference/ci_seeds/), the
# nearest measured stand-in for this campaign's one seed; null for block errors only.
reproduction_seed_reference: reference/ci_seeds

# Default campaign: `snakemake --cores 2` (README: Campaigns, what it costs on 2 cores;
# docs/results.md: what it reduces against the paper).  Both cases, the paper's five chi_f
# each, orifice radii spanning R' = R / r_e from 4 to 15 (Figs. 4, 7, 8).
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm
    silo_radius: 0.027        # m (R_S = 2.16 R at the largest R; the sensitivity study: 2.16-5 R
                              # move W by < 3.5 %)
    fill_height: 0.035        # m (0.65 silo diameters, 3,400-11,500 grains; the sensitivity study:
                              # 0.65-3 diameters move W by < 3 %)
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    orifice_radius: [0.0085, 0.0105, 0.0125]   # R' = 5.7-12.5
    run:
      # the ten points' case-A fill: settled at 1e-2 m g r per grain, poured at t_c / 12.5
      # (docs/performance.md, Levers: each moved W by less than a change of seed)
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.08}
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm: the paper's grains, stiffened
    silo_radius: 0.161        # m: R_S = 2.15 R at R = 75 mm, the paper's silo (config/paper_points.yaml)
    fill_height: 0.15         # m (900 grains for chi_f = 0 to 14,000 for chi_f = 1; W the same at
                              # 0.15-0.3 m, config/stiffness.yaml)
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    orifice_radius: [0.05, 0.075]              # R' = 4-15
    run:
      # k_n, k_t x 100 and gamma_n, gamma_t x 10 (the restitution coefficient and the damping
      # ratios kept): the smallest factor measured at which W, phi_B and V_c / sqrt(2 g R) are
      # those of grains as stiff as case A's (x 289.4) within one seed's scatter; at the paper's
      # k_n = 2000 N/m these grains compress beyond random close packing (docs/results.md,
      # Case B's grains; config/stiffness.yaml measures the factor)
      contact: {kn: 200000.0, kt: 57142.857, gamma_n: 0.3, gamma_t: 0.2}
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}   # the ten points' case-B fill settings
      probes: {interval: 0.02}
      # the crossing rate reaches its steady level within 0.3 s (binned rates of the stiffness
      # study's runs); the slow small orifices stop at 3 s of flow
      discharge: {transient_time: 0.3, max_time: 3.0}
seeds: [1]
threads_per_simulation: 1
run:                          # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  # 1000 steady crossings: W's block error of one run (median 2.1 %, 1.4-4.0 % for 80 % of the
  # runs) is below one seed's scatter of W (3.4 %, reference/ci_seeds)
  discharge: {transient_time: 0.05, steady_crossings: 1000, max_time: 1.2, clog_time: 0.3}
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
  # Tolerances from the CI campaign's eight seeds (reference/ci_seeds): the seeds' mean plus
  # 4 SD.  Whether a value agrees with the paper is the reproduction table's question.
  claims:
    w_increases_with_chi_f: true      # Fig. 2: no step of W below -2 errors, each a block error
                                      # and one seed's scatter of W (3.4 %, seed_scatter_reference)
    # the spread of V_c / sqrt(2 g R) across chi_f (paper: < 1 %): CI seeds A 0.032 +- 0.019,
    # B 0.030 +- 0.031 (SD)
    max_velocity_spread: {A: 0.11, B: 0.16}
    fine_fraction_max_pull: 4.5       # fine fraction per annulus = bulk (no segregation), inside
    fine_fraction_cases: [A]          # r = R - r_c: CI seeds' largest pull 2.1 +- 0.6 (SD); the
                                      # paper's claim (Fig. 6a) is for case A: in case B the rim
                                      # band where coarse centres cannot cross is up to 44 % of the
                                      # orifice, and the interior is depleted
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000
# The paper's ten simulations at its scale (config/paper_points.yaml), overlaid on Figs. 2,
# 5-8 and compared point by point in results/constants/paper_points.csv: the shipped
# reduction (rebuild it with `snakemake --cores 2 paper_points` and point this key at
# results/paper_points to use your own), or null for none.
paper_points_reference: reference/paper_points
# The relative seed scatter that the claim checks (W against chi_f) and the reproduction table
# (results/reproduction.csv) add to a single seed's block errors: the CI campaign's eight seeds
# (reference/ci_seeds/), the nearest measured stand-in for this campaign's one seed; null for
# block errors only.
seed_scatter_reference: reference/ci_seeds

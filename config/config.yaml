# Default campaign: `snakemake --cores 2` (README: what it covers, what it costs on a 2-core
# machine, what it reduces against the paper).  Both cases, the paper's five chi_f each, orifice
# radii spanning R' = R / r_e from 4 to 15 (Figs. 4, 7, 8).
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
      # up to 0.55-0.65 r_f (measured here), so the blow-up guard is raised for case B only.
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
  dt_fraction: 0.02
checks:
  # Bands sized on the CI campaign over three seeds (1, 2, 3; 2026-12-12): the mean of the
  # three +- 4 x the larger of their standard deviation and the typical stated error, stretched
  # to include the paper's value (the CI silos, 1.2-2.8 R wide with fills of 1-2 silo radii,
  # give Omega phi_c about 35 % below the paper's Eq. 7: phi_inf 0.41 +- 0.04 over seeds).
  # Seed spread: a 0.541 +- 0.001, gamma 0.881 +- 0.004, phi_inf 0.413 +- 0.039, alpha
  # 5.7 +- 1.1, C 0.458 +- 0.023, k 1.16 +- 0.12, Eq. 8 rms 0.089 +- 0.016, bulk check rms
  # 0.058 +- 0.034.  The default campaign's values (README) fall inside with smaller errors.
  bands:
    velocity_exponent: [0.44, 0.64]   # paper 0.5; profiles of 6-18 annuli
    gamma: [0.79, 0.97]               # V_c = sqrt(2 g gamma R)
    phi_inf: [0.25, 0.64]             # paper 0.638
    alpha: [1.3, 10.2]                # paper 8.524
    beverloo_C: [0.36, 0.55]          # Beverloo C with d = d_e (0.58 is the textbook value)
    beverloo_k: [0.67, 1.65]          # textbook 1.5
    eq8_rms_deviation: [0.0, 0.155]   # the collapse of Fig. 8
    bulk_check_rms: [0.0, 0.20]       # W = rho phi_B pi R_S^2 v_S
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

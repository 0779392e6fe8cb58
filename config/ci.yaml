# Tiny campaign for CI: every rule and every figure, in a few minutes on 2 cores.
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm
    silo_radius: 0.018        # m
    fill_height: 0.03         # m (sets the number of grains per chi_f)
    chi_f: [0.0, 0.5, 1.0]
    orifice_radius: [0.0065, 0.0075, 0.0085]
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm
    silo_radius: 0.15
    fill_height: 0.08
    chi_f: [0.0, 0.16]
    orifice_radius: [0.0625, 0.075, 0.0875]
seeds: [1]
threads_per_simulation: 1
run:                          # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  discharge: {transient_time: 0.05, steady_crossings: 600, max_time: 3.0, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
engine:
  impact_speed: 0.5
  impact_dt_fraction: 0.02  # time step / contact time of the contact-property impacts only
checks:                       # claims: inherited from config/config.yaml
  # To be replaced by checks.reference (README: Regression reference of the CI campaign) once
  # the reference of this campaign over five seeds is built: issue 12.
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
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000

# Tiny campaign for CI: every rule and every figure, in a few minutes on 2 cores.
#   snakemake --cores 2 --configfile config/ci.yaml
# Each top-level block here replaces config/config.yaml's whole; the keys not here
# (paper_points_reference) keep its values.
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
    run:                      # config/config.yaml's case-B grains and protocol
      contact: {kn: 200000.0, kt: 57142.857, gamma_n: 0.3, gamma_t: 0.2}
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}
      probes: {interval: 0.02}
      discharge: {transient_time: 0.3, max_time: 3.0}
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
checks:
  claims:                     # the claim checks, as in config/config.yaml
    w_increases_with_chi_f: true
    max_velocity_spread: {A: 0.11, B: 0.16}
    fine_fraction_max_pull: 4.5
    fine_fraction_cases: [A]
  # Regression reference (docs/workflow.md: Regression reference of the CI campaign): this campaign
  # over seeds 1-8 (config/ci_reference_seeds.yaml), reduced by the rule 'reference'; every
  # constant listed, every run's W and each case's (and all runs') mean W / reference - 1 must
  # lie within band_sd standard deviations (x sqrt(1 + 1/n)) of the seeds' mean.  CI runs
  # seed 1 (checked against seeds 2-8 alone it passes too: reference/ci_seeds/README.md).
  # The paper's values are reported beside the constants (check.txt), never used for a band.
  reference:
    dir: reference/ci_seeds
    band_sd: 4
    # Not phi_inf and alpha: fitted on R' = 4.3-8.5, below the saturation, they are 99 %
    # correlated and scatter over seeds by 10 % and 19 % with outliers (leaving seed 8 out, it
    # fails both at 4 SD); their combination, the flow rate, is checked through W itself.
    constants: [velocity_exponent, gamma, Omega, beverloo_C, beverloo_k, phi_B_mean, eq8_rms_deviation,
                bulk_check_rms, W_ratio_fine_over_coarse_A, velocity_spread_A]
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000

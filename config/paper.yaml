# The paper's scale (Madrid, Asencio & Maza 2017, Sec. II B): for a cluster.
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# Estimated cost: docs/performance.md, "Campaign cost estimates" (benchmarks/campaign_cost.py,
# calibrated on the default campaign's runs).
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm
    silo_radius: 0.032        # m: 1.2e5 fine grains fill 4 silo diameters
    fill_height: 0.256        # m = 4 silo diameters (35,000 grains at chi_f = 0, 118,000 at 1)
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    # the experiments' range is R = 6.5-19.5 mm; this silo (R_S = 2.1 x the paper's simulated
    # R = 15 mm, as in the paper) holds R up to 15 mm; larger R needs a wider silo
    orifice_radius: [0.0065, 0.008, 0.0095, 0.011, 0.0125, 0.014, 0.015]
    run:
      discharge: {transient_time: 0.2, max_time: 6.0}
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm
    # config/config.yaml's stiffened grains (k_n x 100; the paper's k_n = 2000 N/m compresses
    # them beyond random close packing, docs/results.md: Case B's grains) in a silo of
    # R_S = 2.15 R at the largest R and a 0.3 m fill (W the same at 0.15-0.3 m,
    # config/stiffness.yaml): 3,200 coarse grains at chi_f = 0, 50,000 fine at 1
    silo_radius: 0.215
    fill_height: 0.3
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    orifice_radius: [0.05, 0.0625, 0.075, 0.0875, 0.1]
    run:
      contact: {kn: 200000.0, kt: 57142.857, gamma_n: 0.3, gamma_t: 0.2}
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}
      probes: {interval: 0.02}
      discharge: {transient_time: 0.3, max_time: 10.0}
seeds: [1, 2, 3]
threads_per_simulation: 4
run:                          # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  discharge: {steady_crossings: 5000, clog_time: 0.3}
  checkpoint: {interval_wall_s: 600}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
engine:
  impact_speed: 0.5
  impact_dt_fraction: 0.02  # time step / contact time of the contact-property impacts only
# No bands here (the claims of config/config.yaml apply): tolerance bands are sized from a
# campaign's own statistical spread (config/ci.yaml), and this one has not been run yet.
resources:
  simulate_runtime_min: 600   # 10 h: the longest job is about 2.4 core-hours (one thread)
  simulate_mem_mb: 4000

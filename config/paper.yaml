# The paper's scale (Madrid, Asencio & Maza 2017, Sec. II B): for a cluster.
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/paper.yaml
# Each (case, chi_f) is a paper point of config/paper_points.yaml (its silo, fill and grains:
# the same fills) over a range of orifices and three seeds.  Estimated cost:
# docs/performance.md, "Campaign cost estimates" (benchmarks/campaign_cost.py).
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm: point A's silo, fill and fill protocol
    silo_radius: 0.0322       # m: 1.2e5 fine grains fill 4 silo diameters (config/paper_points.yaml)
    fill_height: 0.2575       # m = 4 silo diameters (35,598 grains at chi_f = 0, 120,144 at 1:
                              # reference/paper_points/points.csv)
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    # the experiments' range is R = 6.5-19.5 mm; this silo (R_S = 2.15 x the paper's simulated
    # R = 15 mm) holds R up to 15 mm; larger R needs a wider silo
    orifice_radius: [0.0065, 0.008, 0.0095, 0.011, 0.0125, 0.014, 0.015]
    run:
      # point A's fill: 16 layers, settled at 1e-2 m g r per grain, poured at t_c / 12.5
      # (config/paper_points.yaml, point A)
      fill: {layers: 16, ke_threshold: 1.0e-2, dt_fraction: 0.08}
      discharge: {transient_time: 0.2, max_time: 6.0}
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm: point B's silo, fill and grains
    # Point B of config/paper_points.yaml, whose comments give the reasons:
    # - grains stiffened to case A's k_n d / (m g) (k_n x 289.4): with the paper's
    #   k_n = 2000 N/m the settled beds are compressed beyond random close packing of rigid
    #   spheres (docs/results.md, Case B's grains);
    # - the paper's silo, R_S = 0.161 m = 2.15 x its R = 75 mm, so R up to 75 mm here
    #   (R' = R / r_e = 4-6 for pure coarse grains, 10-15 for pure fines);
    # - a 0.2 m fill, "sized at phi = 0.6; 1.3 orifice diameters", not the paper's four silo
    #   diameters: the stiff run at 0.4 m beside the ten gives the same W at chi_f = 0.16
    #   (43.67 +- 0.66 and 43.73 +- 0.84 kg/s, reference/paper_points/points.csv).
    # 1,194 (chi_f = 0) to 18,663 (chi_f = 1) grains (points.csv, n_particles).
    silo_radius: 0.161
    fill_height: 0.2
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    orifice_radius: [0.05, 0.05625, 0.0625, 0.06875, 0.075]
    run:
      contact: {kn: 578700.0, kt: 165342.86, gamma_n: 0.5103, gamma_t: 0.3402}
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}
      probes: {interval: 0.02}
      # the longest run (pure coarse grains, R = 50 mm) needs about 46 s for 5000 steady
      # crossings at the flow rate that benchmarks/campaign_cost.py predicts
      discharge: {transient_time: 0.3, max_time: 60.0}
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
  simulate_runtime_min: 600   # 10 h, above the longest job's estimate (docs/performance.md,
                              # Campaign cost estimates)
  simulate_mem_mb: 4000

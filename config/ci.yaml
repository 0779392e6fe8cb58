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
  discharge: {transient_time: 0.05, steady_crossings: 300, max_time: 3.0, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
engine:
  impact_speed: 0.5
  dt_fraction: 0.02
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000

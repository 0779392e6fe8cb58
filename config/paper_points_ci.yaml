# A tiny paper-points campaign for the tests (tests/test_paper_points.py): the same rules and
# analysis as config/paper_points.yaml on silos of a few hundred grains (~1 min).
#   snakemake --cores 2 paper_points --config paper_points_config=config/paper_points_ci.yaml
results_dir: results/paper_points_ci
seeds: [1]
threads_per_simulation: 1
run:                            # tiny silos: 100 crossings in the rate test's earlier interval
  discharge: {steady_crossings: 300, clog_time: 0.3, transient_rate_min_crossings: 100}
  checkpoint: {interval_wall_s: 60}
points:
  A:
    label: case A, tiny
    chi_f: [0.0, 1.0]
    spec:
      case: A
      orifice_radius: 0.0065      # R / r_c = 4.3: the pure-coarse run flows without clogging
      silo_radius: 0.014
      fill_height: 0.025
      discharge: {transient_rate_bin: 0.01, max_time: 2.0}
  B:
    label: case B, tiny
    chi_f: [1.0]
    spec:
      case: B
      orifice_radius: 0.025
      silo_radius: 0.055
      fill_height: 0.06
      discharge: {transient_rate_bin: 0.02, max_time: 3.0}
      probes: {interval: 0.01}
      checks: {max_overlap_fraction: 0.8}
extra:
  A_low_fill:
    label: case A, lower fill
    point: A
    chi_f: 1.0
    spec: {fill_height: 0.018}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
resources:
  simulate_runtime_min: 10
  simulate_mem_mb: 1000

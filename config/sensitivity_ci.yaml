# A tiny sensitivity study for the tests (tests/test_sensitivity.py): the same rules and
# analysis as config/sensitivity.yaml on a 1,000-grain silo, two factors, two seeds (~1 min).
#   snakemake --cores 2 sensitivity --config sensitivity_config=config/sensitivity_ci.yaml
results_dir: results/sensitivity_ci
base:
  case: A
  chi_f: 0.5
  orifice_radius: 0.005
  silo_radius: 0.012
  fill_height: 0.025
  discharge: {transient_time: 0.03, steady_crossings: 250, max_time: 0.6, clog_time: 0.3}
seeds: [1, 2]
factors:
  reinsertion:
    label: reinsertion
    base: "on"
    levels:
      "off": {discharge: {reinsertion: false}}
  friction:
    label: grain friction mu
    base: "0.55"
    levels:
      "0.3": {contact: {mu: 0.3}}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
threads_per_simulation: 1
resources:
  simulate_runtime_min: 10
  simulate_mem_mb: 1000

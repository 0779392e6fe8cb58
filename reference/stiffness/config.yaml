# How stiff must case B's grains be to behave as rigid?  Case B's grains at the paper's
# k_n = 2000 N/m compress beyond random close packing (docs/results.md: Case B's grains); this
# study stiffens them by a factor f (k_n, k_t x f; gamma_n, gamma_t x sqrt(f), which keeps the
# restitution coefficient and the damping ratios) and compares W, phi_B, V_c / sqrt(2 g R)
# and the overlaps against the ten points' grains (f = 289.4, case A's k_n d / (m g)), and
# the fill height at the chosen factor.
#   snakemake --cores 2 sensitivity --config sensitivity_config=config/stiffness.yaml
# Outputs under results/stiffness/ (as the sensitivity study's).
results_dir: results/stiffness
base:                           # silodem run-spec keys (silodem.spec.DEFAULTS)
  case: B                       # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm
  chi_f: 0.16
  orifice_radius: 0.075         # the paper's case-B orifice
  silo_radius: 0.161            # R_S / R = 2.15, the paper's silo (config/paper_points.yaml)
  fill_height: 0.2
  contact: {kn: 578700.0, kt: 165342.86, gamma_n: 0.5103, gamma_t: 0.3402}   # f = 289.4
  fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}
  probes: {interval: 0.02}
  discharge: {transient_rate_bin: 0.12, steady_crossings: 3000, max_time: 20.0, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
seeds: [1, 2]
factors:
  stiffness:
    label: stiffening factor f of k_n
    base: "289.4"
    levels:
      "100": {contact: {kn: 200000.0, kt: 57142.857, gamma_n: 0.3, gamma_t: 0.2}}
      "30": {contact: {kn: 60000.0, kt: 17142.857, gamma_n: 0.164317, gamma_t: 0.109545}}
  fill_height:                  # at f = 100, the default campaign's case-B grains
    label: fill height at f = 100 [m]
    base: "0.2 (f = 289.4)"
    levels:
      "0.15": &f100 {contact: {kn: 200000.0, kt: 57142.857, gamma_n: 0.3, gamma_t: 0.2}, fill_height: 0.15}
      "0.3": {<<: *f100, fill_height: 0.3}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
threads_per_simulation: 1
resources:
  simulate_runtime_min: 60
  simulate_mem_mb: 2000

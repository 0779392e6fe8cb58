# What moves the flow rate: one factor at a time around a base point (docs/results.md: Sensitivity).
#   snakemake --cores 2 sensitivity
# Outputs under results/sensitivity/: sensitivity.nc / .csv (every quantity per level, with
# errors, as ratios to the base point and to Eq. 8 with the paper's constants), per_run.csv,
# sensitivity.pdf / .png.  Each level is the base spec with its keys merged over it.
base:                           # silodem run-spec keys (silodem.spec.DEFAULTS)
  case: A                       # glass, r_f = 1.0 mm, r_c = 1.5 mm
  chi_f: 0.5                    # r_e = 1.25 mm
  orifice_radius: 0.0125        # R' = R / r_e = 10
  silo_radius: 0.027            # R_S / R = 2.16: the default campaign's case-A silo
  fill_height: 0.035            # 0.65 silo diameters: the default campaign's fill
  discharge: {transient_time: 0.05, steady_crossings: 1500, max_time: 1.2, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
seeds: [1, 2]
factors:
  fill_height:
    label: fill height H / D_S
    base: "0.65"
    levels:
      "1.5": {fill_height: 0.081}
      "3": {fill_height: 0.162}
  silo_width:                   # at the base's H / D_S = 0.65
    label: silo width R_S / R
    base: "2.16"
    levels:
      "3.5": {silo_radius: 0.04375, fill_height: 0.056875}
      "5": {silo_radius: 0.0625, fill_height: 0.08125}
  fill_protocol:
    label: fill protocol
    base: loose
    levels:
      dense: {fill: {protocol: dense}}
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
      "0.8": {contact: {mu: 0.8}}
  wall_friction:
    label: wall friction mu_w
    base: "0.55"
    levels:
      "0": {wall_contact: {mu: 0.0}}
  restitution:
    label: gamma_n / paper's
    base: "1"
    levels:
      "0.25": {contact: {gamma_n: 0.0075}}
      "4": {contact: {gamma_n: 0.12}}
  tangential_cap:
    label: tangential cap
    base: elastic
    levels:
      total: {tangential_cap: total}
  contact_reading:
    label: reading of k_n, gamma
    base: contact
    levels:
      yade_series: {contact_reading: yade_series}
  time_step:
    label: t_c / dt
    base: "50"
    levels:
      "100": {dt_fraction: 0.01}
  polydispersity:
    label: polydispersity
    base: "0"
    levels:
      "0.05": {polydispersity: 0.05}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
threads_per_simulation: 1
resources:
  simulate_runtime_min: 60
  simulate_mem_mb: 3000

# The paper's own ten simulations (Madrid, Asencio & Maza 2017, Sec. II B) at its scale:
#   snakemake --cores 2 paper_points        (README: "The paper's ten simulations")
# Outputs under results/paper_points/: points.csv (one row per run: W, Omega phi_c, profile
# fits, phi_B, fine fraction, overlaps, grain counts, wall times, with errors), comparison.csv
# (point by point against the paper), points_{group}.nc (outlet profiles per species, as the
# case datasets of the main workflow), logs and benchmarks.  The shipped copy of the reduced
# results is reference/paper_points/ (provenance in its README); the figures overlay it.
#
# Silo size.  The paper gives R = 15 mm (A) and 75 mm (B), N_f = 1.2e5 grains for pure fines
# and a fill of at least four silo diameters, not the silo.  N_f (4/3) pi r_f^3 = phi pi R_S^2
# x 8 R_S with phi = 0.6 gives R_S = (N_f r_f^3 / (6 phi))^(1/3) = 32.2 mm for case A and
# 161 mm for case B: R_S / R = 2.15 in both cases (both have R / r_f = 15).  Its other count,
# N_c = 2e4 pure coarse grains, is not consistent with the same silo and fill: it would fill
# this silo to 2.3 diameters in case A (below the paper's four) and to 10.4 in case B.  Every
# run here fills to the same height (A: four silo diameters; B: see below).
seeds: [1]
threads_per_simulation: 1
run:                            # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  discharge: {steady_crossings: 5000, clog_time: 0.3}
  checkpoint: {interval_wall_s: 300}
points:                         # the paper's ten: one orifice per case, its five chi_f
  A:
    label: case A (glass, r_c / r_f = 1.5), R = 15 mm
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    spec:
      case: A
      orifice_radius: 0.015
      silo_radius: 0.0322
      fill_height: 0.2575       # 4 silo diameters: 35,000 (chi_f = 0) to 118,000 (chi_f = 1) grains
      # poured in 16 layers, each once the one before has landed (silodem.silo): the grains
      # land at the same capped speed as in a one-shot pour, at 18 % less CPU time measured
      # on a 4,800-grain column of this height (README).  Case B pours at once: its soft
      # grains ring after landing, so a layer would wait its full time
      fill: {layers: 16}
      # the start-up ends when the crossing rate stops rising, in bins of 20 ms (>= 170
      # crossings at the steady rate of every chi_f)
      discharge: {transient_rate_bin: 0.02, max_time: 3.0}
  B:
    label: case B (10 g/cm^3, r_c / r_f = 2.5), R = 75 mm
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    spec:
      case: B
      orifice_radius: 0.075
      silo_radius: 0.161
      # The paper's four silo diameters (1.29 m) is out of reach of its soft grains (k_n d /
      # (m g) = 62 for the coarse): a 0.3 m fill already has fine grains overlapping by 0.61
      # r_f when settled, and at chi_f = 0.06 a fine grain pressed onto the plate outside the
      # orifice once the flow starts passed the blow-up guard, 0.84 r_f 0.59 s after opening
      # (and 0.90 r_f at 2.6 s with the guard at 0.9).  A 0.2 m fill (sized at phi = 0.6; it
      # settles to 0.175 m, 1.2 orifice diameters) runs every chi_f (README: measured)
      fill_height: 0.2
      # bins of 0.12 s hold >= 100 crossings of the pure coarse grains (830 per second)
      discharge: {transient_rate_bin: 0.12, max_time: 12.0}
      # bulk probes every 20 ms (>= 80 samples in every steady window).  Measured at
      # chi_f = 0.16: the default 2 ms (chunks of 28 steps) gives the same W (68.5 +- 0.6
      # against 68.9 +- 0.8 kg/s from the same start) at no higher CPU cost per simulated
      # second (15 against 19 s): not a speed lever, the engine's own cost dominates here
      probes: {interval: 0.02}
      checks: {max_overlap_fraction: 0.8}  # the fines' overlaps under coarse grains (above)
extra:                          # beside the ten, at one chi_f of case B: its fill height and softness
  B_fill_low:
    label: case B, fill height 0.1 m
    point: B                    # the spec of this point, with the keys below merged over it
    chi_f: 0.16
    spec: {fill_height: 0.1}
  B_stiff:
    # k_n d / (m g) of case A's coarse grains (18,000; case B's: 62): k_n x 289.4 =
    # (rho_B / rho_A) (r_cB / r_cA)^2; k_t = 2/7 k_n; gamma_n, gamma_t x sqrt(289.4) keep the
    # restitution coefficient and the damping ratios; the time step is 17 x shorter
    label: case B, stiff grains (k_n = 5.79e5 N/m)
    point: B
    chi_f: 0.16
    spec:
      contact: {kn: 578700.0, kt: 165342.86, gamma_n: 0.5103, gamma_t: 0.3402}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
resources:
  simulate_runtime_min: 120
  simulate_mem_mb: 4000

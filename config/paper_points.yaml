# The paper's own ten simulations (Madrid, Asencio & Maza 2017, Sec. II B) at its scale:
#   snakemake --cores 2 paper_points        (docs/results.md: "The paper's ten simulations")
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
seeds: [1, 2]                   # the ten points' seeds; the runs beside them: extra.<name>.seeds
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
      fill_height: 0.2575       # 4 silo diameters: 35,598 (chi_f = 0) to 120,144 (chi_f = 1) grains
                                # (reference/paper_points/points.csv, n_particles)
      # poured in 16 layers, each once the one before has landed (silodem.filling): the grains
      # land at the same capped speed as in a one-shot pour.  18 % less CPU time on a
      # 4,807-grain column of this height; at this scale no saving is measurable
      # (docs/performance.md, Levers).  Case B pours at once: its soft grains ring after
      # landing, so a layer would wait its full time.
      # Settled at a mean kinetic energy of 1e-2 m g r per grain (rms speed about 1.5 cm/s, a
      # quarter of the bulk's descent speed once the orifice opens), not the default 1e-4:
      # the slow decay below it is half of each fill.  Poured and settled at t_c / 12.5 (12.5
      # steps a contact; the discharge keeps the paper's t_c / 50): the fill only prepares a
      # packing at rest.  Each lever measured on a smaller case (docs/performance.md, Levers:
      # the settling threshold, the fill's time step): the packing and the flow moved less
      # than a change of seed does; the fills cost 30 % less for the threshold, 46 % less at
      # t_c / 25 and 37-41 % less again at t_c / 12.5
      fill: {layers: 16, ke_threshold: 1.0e-2, dt_fraction: 0.08}
      # the start-up ends when the crossing rate stops rising, in bins of 20 ms (>= 170
      # crossings at the steady rate of every chi_f).  Verlet skin 0.14 r_f in the discharge
      # (the fill's 0.2 r_f before the orifice opens): a cost setting, 1-2 % more
      # particle-steps per second on whole discharges of the smaller case
      # (docs/performance.md, Levers)
      discharge: {transient_rate_bin: 0.02, max_time: 3.0, skin_fraction: 0.14}
  B:
    # The paper's case B grains (10 g/cm^3, r_c / r_f = 2.5) with case A's stiffness relative
    # to their weight, k_n d / (m g) = 18,000 for the coarse grains, not the paper's k_n =
    # 2000 N/m (62).  Why (docs/results.md, Case B's grains): with the paper's k_n the
    # settled beds are compressed to phi_B = 0.66-0.71, beyond random close packing of rigid
    # spheres (0.64); pair overlaps reach 0.27-0.61 of the smaller radius (0.2-0.3 m fills);
    # W depends on the fill height (-20 % from a 0.2 m to a 0.1 m fill at chi_f = 0.16) and
    # sits 1.24-1.29 x Eq. 8 (0.2 m fills); and a fine grain pressed onto the plate passes
    # 0.8 r_f before 5000 steady crossings at chi_f = 0.06 in every fill tried (0.15, 0.2,
    # 0.3 m) and at chi_f = 0.16 in a 0.15 m fill.  The paper's k_n runs beside the ten
    # (extra B_soft*), where they complete.
    # k_n x 289.4 = (rho_B / rho_A) (r_cB / r_cA)^2; k_t = 2/7 k_n; gamma_n, gamma_t x
    # sqrt(289.4) keep the restitution coefficient and the damping ratios; time step 17 x
    # shorter.
    label: case B (10 g/cm^3, r_c / r_f = 2.5, stiff grains), R = 75 mm
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    spec:
      case: B
      orifice_radius: 0.075
      silo_radius: 0.161
      contact: {kn: 578700.0, kt: 165342.86, gamma_n: 0.5103, gamma_t: 0.3402}
      # 0.2 m (sized at phi = 0.6; 1.3 orifice diameters), not the paper's four silo diameters
      # (1.29 m: 6.4 x the grains, a 2.5 x longer pour; its cost: docs/results.md, Case B's
      # grains); the stiff run at 0.4 m beside the ten (extra B_fill_high, above the 1.2 silo
      # diameters at which the Janssen effect screens the fill height) measures what the
      # height does to W
      fill_height: 0.2
      # rate bins of 0.12 s, as for the paper's k_n (>= 60 crossings each at the pure coarse
      # grains' rate); max_time well above the longest run (pure coarse: about 12 s)
      discharge: {transient_rate_bin: 0.12, max_time: 20.0}
      # settled at 1e-2 m g r per grain and poured at t_c / 25 (docs/performance.md,
      # Levers: measured at chi_f = 0.16 and 0, two seeds: fills 77-79 % cheaper, W and the
      # profiles moved as a change of seed does; the settled bed 2.4 % taller)
      fill: {ke_threshold: 1.0e-2, dt_fraction: 0.04}
      # bulk probes every 20 ms (>= 80 samples in every steady window; the default 2 ms gave
      # the same W at chi_f = 0.16 with the paper's k_n, docs/performance.md)
      probes: {interval: 0.02}
extra:                          # beside the ten, at one chi_f of case B: fill height and softness
  B_fill_high:
    label: case B, stiff grains, fill height 0.4 m
    point: B                    # the spec of this point, with the keys below merged over it
    seeds: [1]
    chi_f: 0.16
    spec: {fill_height: 0.4}
  B_soft:
    # the paper's contact (k_n = 2000 N/m, silodem.spec.DEFAULTS) with its guard raised to
    # 0.8 of the radius: the fines' overlaps under coarse grains (above)
    label: case B, paper's k_n = 2000 N/m
    point: B
    seeds: [1]
    chi_f: 0.16
    # Filled as before (settled at the default 1e-4 m g r, at the discharge's time step): the
    # stiff grains' fill levers were not measured on these soft ones, which ring after landing
    spec: &soft
      contact: {kn: 2000.0, kt: 571.4285714285714, gamma_n: 0.03, gamma_t: 0.02}
      checks: {max_overlap_fraction: 0.8}
      fill: {ke_threshold: 1.0e-4, dt_fraction: null}
  B_soft_coarse:
    label: case B, paper's k_n = 2000 N/m, pure coarse
    point: B
    seeds: [1]
    chi_f: 0.0
    spec: *soft
  B_soft_fill_low:
    label: case B, paper's k_n = 2000 N/m, fill height 0.1 m
    point: B
    seeds: [1]
    chi_f: 0.16
    spec: {<<: *soft, fill_height: 0.1}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
resources:
  simulate_runtime_min: 120
  simulate_mem_mb: 4000

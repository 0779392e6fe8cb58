# Default campaign: `snakemake --cores 2` (README: what it covers, what it costs on a 2-core
# machine, what it reduces against the paper).  Both cases, the paper's five chi_f each, orifice
# radii spanning R' = R / r_e from 4.3 to 20 (Figs. 4, 7, 8).
campaign:
  A:                          # glass, r_f = 1.0 mm, r_c = 1.5 mm
    silo_radius: 0.027        # m (paper: larger; >= 2.1 R here)
    fill_height: 0.035        # m (3,000-11,000 grains; paper: >= 4 silo diameters)
    chi_f: [0.0, 0.25, 0.5, 0.75, 1.0]
    orifice_radius: [0.0065, 0.0085, 0.0105, 0.0125]
  B:                          # 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm
    silo_radius: 0.25
    fill_height: 0.1          # m (1,400 grains for chi_f = 0 to 22,500 for chi_f = 1; taller
                              # fills of these soft heavy grains overlap > r_f/2 at the floor)
    chi_f: [0.0, 0.02, 0.06, 0.16, 1.0]
    orifice_radius: [0.05, 0.075, 0.1]
    run:
      discharge: {transient_time: 0.15, max_time: 5.0}   # heavier, larger grains: slower
      # The paper's k_n = 2000 N/m is soft for these grains (k_n d / (m g) ~ 60 for coarse):
      # a fine grain pressed by coarse ones against the floor or near the orifice overlaps by
      # up to 0.55-0.65 r_f (measured here), so the blow-up guard is raised for case B only.
      checks: {max_overlap_fraction: 0.8}
seeds: [1]
threads_per_simulation: 1
run:                          # silodem run-spec keys shared by every run (silodem.spec.DEFAULTS)
  discharge: {transient_time: 0.05, steady_crossings: 1500, max_time: 1.2, clog_time: 0.3}
  checkpoint: {interval_wall_s: 60}
analysis:
  annulus_width_over_r_fine: 1.0
  blocks: 10
engine:
  impact_speed: 0.5
  dt_fraction: 0.02
checks:
  # Bands for the CI campaign (2 cases, 15 runs of 300 steady crossings), set from its first
  # realisation (2026-12-12): each spans at least 3 of that run's standard errors around its
  # value, and includes the paper's value where the tiny silos allow it (they give Omega
  # phi_c about 25 % below the paper's Eq. 7, so phi_inf is low).  To be re-sized from the
  # spread over several seeds.
  bands:
    velocity_exponent: [0.35, 0.75]   # paper 0.5; profiles of 6-18 annuli
    gamma: [0.6, 1.1]                 # V_c = sqrt(2 g gamma R)
    phi_inf: [0.30, 0.75]             # paper 0.638
    alpha: [3.0, 14.0]                # paper 8.524
    beverloo_C: [0.35, 0.70]          # Beverloo C with d = d_e (0.58 is the textbook value)
    beverloo_k: [0.5, 2.2]            # textbook 1.5
    eq8_rms_deviation: [0.0, 0.15]    # the collapse of Fig. 8
    bulk_check_rms: [0.0, 0.25]       # W = rho phi_B pi R_S^2 v_S in small silos
  claims:
    w_increases_with_chi_f: true      # Fig. 2: more fines, more flow
    max_velocity_spread: 0.30         # scaled centre velocity across chi_f (paper: < 1 %, 7 %)
    fine_fraction_max_pull: 4.0       # fine fraction per annulus = bulk (no segregation), inside
    fine_fraction_cases: [A]          # r = R - r_c; the paper's claim (Fig. 6a) is for case A: in
                                      # case B the rim band where coarse centres cannot cross is
                                      # up to 44 % of the orifice, and the interior is depleted
resources:
  simulate_runtime_min: 30
  simulate_mem_mb: 2000

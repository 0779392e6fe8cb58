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

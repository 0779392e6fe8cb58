# Default campaign (see README.md for what it covers and what it costs).
# The paper's simulated materials (src/silodem/presets.py): A = glass 1.0/1.5 mm, B = 10 g/cm^3 5/12.5 mm.
cases: [A, B]

engine:
  impact_speed: 0.5      # m/s, head-on impact speed of the contact-property table
  dt_fraction: 0.02      # time step as a fraction of the shortest contact time (paper: 1/50)

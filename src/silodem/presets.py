"""The paper's two simulated materials (Madrid, Asencio & Maza 2017, Sec. II B), SI units.

Case A replicates the experiment (glass beads r_f = 1.0 mm, r_c = 1.5 mm); case B enhances
inertia and size ratio (rho = 10 g/cm^3, r_f = 5 mm, r_c = 12.5 mm, r_c/r_f = 2.5).  chi_f
are the fine mass fractions simulated: the paper lists them for case B (number fractions 0,
0.25, 0.5, 0.75, 1); for case A it shows chi_f = 0.5 and five mixtures, taken here as 0, 0.25,
0.5, 0.75, 1 (an assumption).  The orifice radius is the paper's simulated one.
"""
from types import MappingProxyType

CASES = MappingProxyType({
    "A": MappingProxyType(dict(density=2400.0, r_fine=1.0e-3, r_coarse=1.5e-3, orifice_radius=1.5e-2,
                               chi_f=(0.0, 0.25, 0.5, 0.75, 1.0))),
    "B": MappingProxyType(dict(density=10000.0, r_fine=5.0e-3, r_coarse=12.5e-3, orifice_radius=7.5e-2,
                               chi_f=(0.0, 0.02, 0.06, 0.16, 1.0))),
})


def case(name: str):
    """The preset of case ``name`` ('A' or 'B')."""
    try:
        return CASES[name]
    except KeyError:
        raise ValueError(f"unknown case {name!r}: allowed are {sorted(CASES)}") from None

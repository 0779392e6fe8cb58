"""Contact-law parameters and the analytic contact time (SI units throughout)."""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, asdict

import numpy as np

#: Largest allowed time step as a fraction of the shortest contact time.  Velocity Verlet is
#: stable up to dt = (2/pi) t_c for an undamped linear spring; accuracy of restitution and
#: contact duration needs far less.  The paper's runs use t_c/50.
MAX_DT_FRACTION = 0.1


#: Coulomb caps of the tangential force (silodem.contact): 'elastic' compares only k_t zeta
#: with mu F_n (YADE, LIGGGHTS; the default), 'total' caps the whole force with its dashpot
#: (the paper's literal F_t = min(mu F_n, |k_t zeta - gamma_t v_t|)).
TANGENTIAL_CAPS = ("elastic", "total")


@dataclass(frozen=True)
class ContactParams:
    """Linear spring-dashpot contact with Coulomb friction (one set for particle pairs, one
    for walls; by default the same).

    kn: normal stiffness [N/m]; kt: tangential stiffness [N/m]; gamma_n, gamma_t: absolute
    normal and tangential damping coefficients [N s/m]; mu: Coulomb friction coefficient [-];
    tangential_cap: one of TANGENTIAL_CAPS.  Defaults are the paper's values (k_t = 2/7 k_n).
    """

    kn: float = 2000.0
    kt: float = 2000.0 * 2.0 / 7.0
    gamma_n: float = 0.03
    gamma_t: float = 0.02
    mu: float = 0.55
    tangential_cap: str = "elastic"

    def __post_init__(self):
        if self.tangential_cap not in TANGENTIAL_CAPS:
            raise ValueError(f"contact parameter tangential_cap={self.tangential_cap!r}: allowed are "
                             f"{list(TANGENTIAL_CAPS)}")
        for name, value in asdict(self).items():
            if name == "tangential_cap":
                continue
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
                raise ValueError(f"contact parameter {name}={value!r} must be a finite number")
            object.__setattr__(self, name, float(value))
        if self.kn <= 0:
            raise ValueError(f"contact parameter kn={self.kn} must be > 0 N/m")
        for name in ("kt", "gamma_n", "gamma_t", "mu"):
            if getattr(self, name) < 0:
                raise ValueError(f"contact parameter {name}={getattr(self, name)} must be >= 0")

    def as_array(self) -> np.ndarray:
        """The parameters in kernel order: kn, kt, gamma_n, gamma_t, mu, cap (0 elastic, 1 total)."""
        return np.array([self.kn, self.kt, self.gamma_n, self.gamma_t, self.mu,
                         float(TANGENTIAL_CAPS.index(self.tangential_cap))], dtype=np.float64)


#: The paper's contact parameters (Madrid, Asencio & Maza 2017, Sec. II B).
PAPER_CONTACT = ContactParams()


def contact_time(m_eff: float, kn: float, gamma_n: float) -> float:
    """Duration [s] of a linear spring-dashpot collision without the force clamp.

    t_c = pi / sqrt(kn/m_eff - (gamma_n/(2 m_eff))^2), with m_eff the reduced mass of a pair
    or the particle's mass against a wall.  Raises ValueError for an overdamped contact.
    """
    w2 = kn / m_eff - (gamma_n / (2.0 * m_eff)) ** 2
    if w2 <= 0:
        raise ValueError(
            f"contact is overdamped for m_eff={m_eff:.3e} kg (kn={kn}, gamma_n={gamma_n}): "
            "no contact time is defined; lower gamma_n or use heavier particles")
    return math.pi / math.sqrt(w2)

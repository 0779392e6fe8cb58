"""Binary collisions simulated with the engine: the measurement behind the verification tests
and the table of restitution coefficients and contact times of the paper's materials."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import math

from .params import PAPER_CONTACT, ContactParams, contact_time
from .presets import case
from .system import System
from .walls import Plane


@dataclass(frozen=True)
class Impact:
    """Outcome of one collision.  velocities, angular_velocities: (bodies, 3) after the contact
    [m/s, rad/s]; duration: time with a non-zero contact force [s] (resolution dt);
    max_overlap [m]; dt [s]; energy_before/after: kinetic energy [J] (translation + rotation);
    max_energy: the largest kinetic energy seen during the contact [J]."""

    velocities: np.ndarray
    angular_velocities: np.ndarray
    duration: float
    max_overlap: float
    dt: float
    energy_before: float
    energy_after: float
    max_energy: float


def simulate_impact(radii, densities, velocities, angular_velocities=None,
                    contact: ContactParams = PAPER_CONTACT, dt_fraction=1e-3,
                    max_contact_times=20.0) -> Impact:
    """Collide two spheres, or one sphere with a wall, without gravity.

    One radius: the sphere touches the plane z = 0 from above at t = 0 (contact normal -z).
    Two radii: sphere 0 at the origin touches sphere 1 on the +x axis at t = 0.  velocities and
    angular_velocities (bodies, 3) are the initial ones; they must bring the bodies together.
    dt is dt_fraction times the shortest contact time.  Runs until the contact force has
    vanished and the bodies separate.
    """
    radii = np.atleast_1d(np.asarray(radii, dtype=float))
    n = radii.size
    if n not in (1, 2):
        raise ValueError(f"simulate_impact takes one or two radii, got {n}")
    if n == 1:
        pos, walls = np.array([[0.0, 0.0, radii[0]]]), [Plane((0, 0, 0), (0, 0, 1))]
    else:
        pos, walls = np.array([[0.0, 0.0, 0.0], [radii[0] + radii[1], 0.0, 0.0]]), []
    sim = System(pos, radii, densities, velocities=np.reshape(velocities, (n, 3)),
                 angular_velocities=None if angular_velocities is None else np.reshape(angular_velocities, (n, 3)),
                 contact=contact, walls=walls, gravity=(0.0, 0.0, 0.0), dt_fraction=dt_fraction,
                 skin=0.5 * float(radii.min()))
    e0 = sim.kinetic_energy()
    emax, in_contact, max_overlap, started = e0, 0, 0.0, False
    limit = int(max_contact_times / dt_fraction)
    for _ in range(limit):
        touching = np.any(sim.forces != 0.0)
        if touching:
            started = True
            in_contact += 1
            max_overlap = max(max_overlap, sim.max_overlap())
        elif started:
            break
        sim.step(1)
        emax = max(emax, sim.kinetic_energy())
    else:
        raise RuntimeError(f"collision did not end within {max_contact_times} contact times")
    return Impact(sim.velocities, sim.angular_velocities, in_contact * sim.dt, max_overlap,
                  sim.dt, e0, sim.kinetic_energy(), emax)


def clamped_restitution(m_eff: float, kn: float, gamma_n: float) -> tuple[float, float]:
    """Analytic (duration [s], restitution) of a linear spring-dashpot collision whose force
    is clamped at zero: it ends when kn*delta + gamma_n*d(delta)/dt = 0, before the overlap
    closes.  m_eff: reduced mass (the particle's mass against a wall) [kg]."""
    beta, w0sq = gamma_n / (2 * m_eff), kn / m_eff
    w = math.pi / contact_time(m_eff, kn, gamma_n)
    te = (math.pi - math.atan2(2 * beta * w, w0sq - 2 * beta**2)) / w
    return te, math.exp(-beta * te) * (beta / w * math.sin(w * te) - math.cos(w * te))


def contact_properties(case_name: str, contact: ContactParams = PAPER_CONTACT, speed=0.5,
                       dt_fraction=0.02):
    """Normal restitution coefficient and contact duration of every contact type of a case
    (fine-fine, fine-coarse, coarse-coarse, fine-wall, coarse-wall): analytic values next to
    those measured with the engine at a head-on impact of ``speed`` [m/s] and time step
    dt_fraction * t_c.  Returns a list of dicts (one per contact type)."""
    p = case(case_name)
    rho, radii = p["density"], {"fine": p["r_fine"], "coarse": p["r_coarse"]}
    mass = {k: 4.0 / 3.0 * math.pi * r**3 * rho for k, r in radii.items()}
    kinds = [("fine", "fine"), ("fine", "coarse"), ("coarse", "coarse"), ("fine", "wall"), ("coarse", "wall")]
    rows = []
    for a, b in kinds:
        if b == "wall":
            m_eff = mass[a]
            res = simulate_impact([radii[a]], rho, [[0, 0, -speed]], contact=contact, dt_fraction=dt_fraction)
            e_sim = res.velocities[0, 2] / speed
        else:
            m_eff = mass[a] * mass[b] / (mass[a] + mass[b])
            res = simulate_impact([radii[a], radii[b]], rho, [[speed, 0, 0], [0, 0, 0]],
                                  contact=contact, dt_fraction=dt_fraction)
            e_sim = (res.velocities[1, 0] - res.velocities[0, 0]) / speed
        te, e = clamped_restitution(m_eff, contact.kn, contact.gamma_n)
        rows.append(dict(case=case_name, contact=f"{a}-{b}", m_eff_kg=m_eff,
                         t_contact_unclamped_s=contact_time(m_eff, contact.kn, contact.gamma_n),
                         t_contact_s=te, t_contact_simulated_s=res.duration,
                         restitution=e, restitution_simulated=e_sim,
                         max_overlap_over_radius=res.max_overlap / radii[a],
                         dt_s=res.dt))
    return rows

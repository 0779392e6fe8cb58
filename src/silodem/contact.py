"""The contact law, shared by particle pairs and walls (one function, one behaviour).

Normal: F_n = max(0, kn*delta + gamma_n*d(delta)/dt), never attractive.
Tangential: the spring displacement s (of the first body relative to the second, kept per
contact) is rotated into the current tangent plane keeping its length, then incremented by
v_t*dt.  Two Coulomb caps (``cap_total``):
* 0, elastic cap (default; YADE and LIGGGHTS): the elastic force -kt*s is compared with mu*F_n;
  when it exceeds it, s is reset to the Coulomb limit and the force is -kt*s (the dashpot is
  dropped while sliding); otherwise F_t = -kt*s - gamma_t*v_t.  |F_t| can exceed mu*F_n while
  sticking (the dashpot on top), e.g. at the start of a grazing impact.
* 1, total cap (the paper's literal law F_t = min(mu F_n, |kt s + gamma_t v_t|)): the trial
  force -kt*s - gamma_t*v_t is compared with mu*F_n; when it exceeds it, the force is scaled to
  mu*F_n and the spring is set to the one that gives it, s = -(F_t + gamma_t*v_t)/kt
  (Luding 2008, Granular Matter 10, 235).
A contact with mu*F_n = 0 (clamped normal force, or no friction) carries no tangential force
and its spring is reset.
"""
import math

from ._jit import inline_kernel


@inline_kernel
def _spring(nx, ny, nz, vcx, vcy, vcz, sx, sy, sz, kn, delta, gn, dt_spring):
    """Normal force magnitude, tangential velocity and the spring rotated into the tangent
    plane (keeping its length) and incremented by v_t dt_spring."""
    vn = vcx * nx + vcy * ny + vcz * nz          # rate of overlap growth
    fn = kn * delta + gn * vn
    fn = fn if fn > 0.0 else 0.0
    vtx = vcx - vn * nx
    vty = vcy - vn * ny
    vtz = vcz - vn * nz
    s2 = sx * sx + sy * sy + sz * sz
    sn = sx * nx + sy * ny + sz * nz
    px = sx - sn * nx
    py = sy - sn * ny
    pz = sz - sn * nz
    p2 = px * px + py * py + pz * pz
    scale = math.sqrt(s2 / p2) if p2 > 0.0 else 0.0
    return (fn, vtx, vty, vtz, px * scale + vtx * dt_spring, py * scale + vty * dt_spring,
            pz * scale + vtz * dt_spring)


@inline_kernel
def _elastic_cap(fn, vtx, vty, vtz, sx, sy, sz, kt, gt, mu):
    """Elastic cap (module doc): (ftx, fty, ftz, sx, sy, sz)."""
    ftx = -kt * sx
    fty = -kt * sy
    ftz = -kt * sz
    fe2 = ftx * ftx + fty * fty + ftz * ftz
    fmax = mu * fn
    sliding = fe2 > fmax * fmax                 # spring reset to the Coulomb limit, no dashpot
    ratio = fmax / math.sqrt(fe2) if sliding else 1.0
    # no normal force or no friction: no tangential force, spring reset
    ratio = ratio if fmax != 0.0 else 0.0
    damping = gt if (fmax != 0.0 and not sliding) else 0.0
    return (ftx * ratio - damping * vtx, fty * ratio - damping * vty, ftz * ratio - damping * vtz,
            sx * ratio, sy * ratio, sz * ratio)


@inline_kernel
def _total_cap(fn, vtx, vty, vtz, sx, sy, sz, kt, gt, mu):
    """Total cap (module doc): (ftx, fty, ftz, sx, sy, sz)."""
    gx = -kt * sx - gt * vtx
    gy = -kt * sy - gt * vty
    gz = -kt * sz - gt * vtz
    g2 = gx * gx + gy * gy + gz * gz
    fmax = mu * fn
    slip = g2 > fmax * fmax
    ratio = fmax / math.sqrt(g2) if slip else 1.0
    ratio = ratio if fmax != 0.0 else 0.0
    ftx = gx * ratio
    fty = gy * ratio
    ftz = gz * ratio
    inv_kt = 1.0 / kt if kt > 0.0 else 0.0
    # sliding: the spring that gives the capped force; no force: spring reset
    ux = -(ftx + gt * vtx) * inv_kt if slip else sx
    uy = -(fty + gt * vty) * inv_kt if slip else sy
    uz = -(ftz + gt * vtz) * inv_kt if slip else sz
    keep = fmax != 0.0
    return ftx, fty, ftz, (ux if keep else 0.0), (uy if keep else 0.0), (uz if keep else 0.0)


@inline_kernel
def contact_force_elastic(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, dt_spring):
    """contact_force with the elastic cap (the pair loop's default kernel)."""
    fn, vtx, vty, vtz, sx, sy, sz = _spring(nx, ny, nz, vcx, vcy, vcz, sx, sy, sz, kn, delta, gn, dt_spring)
    ftx, fty, ftz, sx, sy, sz = _elastic_cap(fn, vtx, vty, vtz, sx, sy, sz, kt, gt, mu)
    return fn, ftx, fty, ftz, sx, sy, sz


@inline_kernel
def contact_force_total(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, dt_spring):
    """contact_force with the total cap."""
    fn, vtx, vty, vtz, sx, sy, sz = _spring(nx, ny, nz, vcx, vcy, vcz, sx, sy, sz, kn, delta, gn, dt_spring)
    ftx, fty, ftz, sx, sy, sz = _total_cap(fn, vtx, vty, vtz, sx, sy, sz, kt, gt, mu)
    return fn, ftx, fty, ftz, sx, sy, sz


@inline_kernel
def contact_force(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, cap_total, dt_spring):
    """Force of one contact on its first body.

    n: unit normal from the first body towards the second; delta > 0: overlap [m];
    vc: velocity of the first body's contact point relative to the second's [m/s];
    s: tangential spring displacement from the previous step [m]; cap_total: 0 elastic cap,
    1 total cap (module doc); dt_spring: time step used to increment the spring [s] (0 to
    evaluate forces without advancing the history).
    Returns (fn, ftx, fty, ftz, sx, sy, sz): the normal force magnitude [N] (the force is
    -fn*n), the tangential force vector [N] and the updated spring displacement [m].
    Each law is written without branches (every quantity computed, then selected) so that
    LLVM can vectorise a loop over contacts; the pair and wall-slot loops therefore call the
    law of their cap directly (forces.pair_forces, wall_slot_forces and their total-cap
    twins), not this choice between them.
    """
    if cap_total != 0.0:
        return contact_force_total(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, dt_spring)
    return contact_force_elastic(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, dt_spring)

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
def contact_force(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, cap_total, dt_spring):
    """Force of one contact on its first body.

    n: unit normal from the first body towards the second; delta > 0: overlap [m];
    vc: velocity of the first body's contact point relative to the second's [m/s];
    s: tangential spring displacement from the previous step [m]; cap_total: 0 elastic cap,
    1 total cap (module doc); dt_spring: time step used to increment the spring [s] (0 to
    evaluate forces without advancing the history).
    Returns (fn, ftx, fty, ftz, sx, sy, sz): the normal force magnitude [N] (the force is
    -fn*n), the tangential force vector [N] and the updated spring displacement [m].
    """
    # Written without branches (every quantity computed, then selected) so that LLVM can
    # vectorise the pair loop; the selected values are the same as with branches.
    vn = vcx * nx + vcy * ny + vcz * nz          # rate of overlap growth
    fn = kn * delta + gn * vn
    fn = fn if fn > 0.0 else 0.0
    vtx = vcx - vn * nx
    vty = vcy - vn * ny
    vtz = vcz - vn * nz
    # rotate the stored spring into the current tangent plane, keeping its length
    s2 = sx * sx + sy * sy + sz * sz
    sn = sx * nx + sy * ny + sz * nz
    px = sx - sn * nx
    py = sy - sn * ny
    pz = sz - sn * nz
    p2 = px * px + py * py + pz * pz
    scale = math.sqrt(s2 / p2) if p2 > 0.0 else 0.0
    sx = px * scale + vtx * dt_spring
    sy = py * scale + vty * dt_spring
    sz = pz * scale + vtz * dt_spring
    fmax = mu * fn
    friction = fmax != 0.0
    # elastic cap: only -kt*s is compared with mu*F_n
    ftx = -kt * sx
    fty = -kt * sy
    ftz = -kt * sz
    fe2 = ftx * ftx + fty * fty + ftz * ftz
    sliding = fe2 > fmax * fmax                 # spring reset to the Coulomb limit, no dashpot
    ratio = fmax / math.sqrt(fe2) if sliding else 1.0
    # no normal force or no friction: no tangential force, spring reset
    ratio = ratio if friction else 0.0
    damping = gt if (friction and not sliding) else 0.0
    ex = ftx * ratio - damping * vtx
    ey = fty * ratio - damping * vty
    ez = ftz * ratio - damping * vtz
    # total cap: the trial force with its dashpot is compared with mu*F_n
    gx = ftx - gt * vtx
    gy = fty - gt * vty
    gz = ftz - gt * vtz
    g2 = gx * gx + gy * gy + gz * gz
    slip = g2 > fmax * fmax
    tratio = fmax / math.sqrt(g2) if slip else 1.0
    tratio = tratio if friction else 0.0
    tx = gx * tratio
    ty = gy * tratio
    tz = gz * tratio
    inv_kt = 1.0 / kt if kt > 0.0 else 0.0
    total = cap_total != 0.0
    # springs: elastic cap scaled to the limit; total cap set to give the capped force
    ux = -(tx + gt * vtx) * inv_kt if slip else sx
    uy = -(ty + gt * vty) * inv_kt if slip else sy
    uz = -(tz + gt * vtz) * inv_kt if slip else sz
    ux = ux if friction else 0.0
    uy = uy if friction else 0.0
    uz = uz if friction else 0.0
    sx = ux if total else sx * ratio
    sy = uy if total else sy * ratio
    sz = uz if total else sz * ratio
    return fn, (tx if total else ex), (ty if total else ey), (tz if total else ez), sx, sy, sz

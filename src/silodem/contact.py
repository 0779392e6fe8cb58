"""The contact law, shared by particle pairs and walls (one function, one behaviour).

Normal: F_n = max(0, kn*delta + gamma_n*d(delta)/dt), never attractive.
Tangential: the spring displacement s (of the first body relative to the second, kept per
contact) is rotated into the current tangent plane keeping its length, then incremented by
v_t*dt.  The elastic force -kt*s is compared with mu*F_n (as YADE and LIGGGHTS do): when it
exceeds it, s is reset to the Coulomb limit and the force is -kt*s (the dashpot is dropped
while sliding); otherwise F_t = -kt*s - gamma_t*v_t.  A contact with mu*F_n = 0 (clamped
normal force, or no friction) carries no tangential force and its spring is reset.
"""
import math

from ._jit import inline_kernel


@inline_kernel
def contact_force(nx, ny, nz, delta, vcx, vcy, vcz, sx, sy, sz, kn, kt, gn, gt, mu, dt_spring):
    """Force of one contact on its first body.

    n: unit normal from the first body towards the second; delta > 0: overlap [m];
    vc: velocity of the first body's contact point relative to the second's [m/s];
    s: tangential spring displacement from the previous step [m]; dt_spring: time step used to
    increment the spring [s] (0 to evaluate forces without advancing the history).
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
    sx *= ratio
    sy *= ratio
    sz *= ratio
    ftx = ftx * ratio - damping * vtx
    fty = fty * ratio - damping * vty
    ftz = ftz * ratio - damping * vtz
    return fn, ftx, fty, ftz, sx, sy, sz

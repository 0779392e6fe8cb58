"""Convert a LIGGGHTS settled-packing dump into (a) a LIGGGHTS data file for the
discharge box (periodic in z, zlo=-zbelow, zhi = top of packing + headroom) and
(b) a plain 'x y z r' text file for YADE, plus the STL meshes.
Usage: python3 make_packing.py packing_N.dump OUTDIR [headroom=0.02]"""
import sys, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from silo_params import rho, zbelow
import make_geom


def write_case(pts, out, ztop, source):
    """Write packing.data, cyl.stl and bottom.stl for the spheres pts [(x, y, z, r)] [m]
    (sorted by z) in a discharge box topped at ztop [m] into folder out."""
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "packing.data"), "w") as f:
        f.write(f"LIGGGHTS data file: settled packing from {source}\n\n")
        f.write(f"{len(pts)} atoms\n1 atom types\n\n")
        f.write(f"-0.026 0.026 xlo xhi\n-0.026 0.026 ylo yhi\n{-zbelow:.6f} {ztop:.6f} zlo zhi\n\nAtoms\n\n")
        for k, (x, y, z, r) in enumerate(pts):
            f.write(f"{k+1} 1 {2*r:.6g} {rho:g} {x:.9g} {y:.9g} {z:.9g}\n")
    make_geom.write_stl(os.path.join(out, "cyl.stl"), make_geom.cylinder(ztop - 1e-3), "cyl")
    make_geom.write_stl(os.path.join(out, "bottom.stl"), make_geom.annulus(make_geom.R, make_geom.RS + 1e-3), "bottom")


if __name__ == "__main__":
    dump, out = sys.argv[1], sys.argv[2]
    head = float(sys.argv[3]) if len(sys.argv) > 3 else 0.02
    lines = open(dump).read().split("\n")
    i = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    rows = [l.split() for l in lines[i + 1:] if l.strip()]
    ix, iy, iz, ir = (cols.index(c) for c in ("x", "y", "z", "radius"))
    pts = sorted(((float(r[ix]), float(r[iy]), float(r[iz]), float(r[ir])) for r in rows), key=lambda p: p[2])
    zmax = max(p[2] + p[3] for p in pts)
    ztop = zmax + head
    write_case(pts, out, ztop, os.path.basename(dump))
    with open(os.path.join(out, "packing.txt"), "w") as f:
        f.write(f"# x y z r   zlo={-zbelow} ztop={ztop}\n")
        for (x, y, z, r) in pts:
            f.write(f"{x:.9g} {y:.9g} {z:.9g} {r:.6g}\n")
    with open(os.path.join(out, "box.txt"), "w") as f:
        f.write(f"N={len(pts)} zlo={-zbelow} ztop={ztop:.6f} packing_top={zmax:.6f}\n")
    print(f"N={len(pts)} packing top={zmax:.5f} m box z=[{-zbelow},{ztop:.5f}]")

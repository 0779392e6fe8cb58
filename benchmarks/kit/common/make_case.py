"""Write the reference codes' inputs of one shipped case (the LIGGGHTS data file and the STL
meshes, which make_packing.py derives from the settled packing) from the case's packing.txt.
Usage: python3 make_case.py CASE_DIR OUTDIR  (OUTDIR also receives packing.txt and box.txt)"""
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_packing import write_case

case, out = sys.argv[1], sys.argv[2]
with open(os.path.join(case, "packing.txt")) as f:
    header = f.readline()
    pts = [tuple(float(v) for v in line.split()) for line in f if line.strip()]
ztop = float(header.split("ztop=")[1].split()[0])
write_case(pts, out, ztop, f"packing_{len(pts)}.dump")
for name in ("packing.txt", "box.txt"):
    shutil.copyfile(os.path.join(case, name), os.path.join(out, name))

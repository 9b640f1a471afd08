"""Pack preset A by exact rolling, find μ* (the least friction at which the pile stands) and
draw the packing with matplotlib.

    python examples/pack_and_draw.py [OUTPUT.png]

Runs as written after ``pip install ./python`` (and ``pip install matplotlib``); the tests run it
with the non-interactive Agg backend (``MPLBACKEND=Agg``).
"""

import sys

import matplotlib.pyplot as plt
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle

import grainpack

output = sys.argv[1] if len(sys.argv) > 1 else "packing.png"

packing = grainpack.pack(grading="A", seed=1, method="rolling")
analysis = packing.analyze()
least = packing.forces(least_friction=True)
print(f"{len(packing)} disks, void ratio {analysis['void_ratio']:.3f}, "
      f"coordination {analysis['coordination_number']:.2f}")
print(least["verdict"])

box = packing.box
fig, ax = plt.subplots(figsize=(8, 4.5))
disks = [Circle((x, y), r) for x, y, r in zip(packing.x, packing.y, packing.r)]
ax.add_collection(PatchCollection(disks, facecolor="tan", edgecolor="black", linewidth=0.5))
ax.plot([0, 0, box["width"], box["width"]], [box["height"] + box["overfill"], 0, 0,
        box["height"] + box["overfill"]], color="black")
ax.axhline(box["height"], color="grey", linestyle="--", linewidth=0.8)
ax.set_xlim(-5, box["width"] + 5)
ax.set_ylim(-5, box["height"] + box["overfill"] + 5)
ax.set_aspect("equal")
mu = least["mu_star"]
ax.set_title(f"grading A, seed 1, rolling: e = {analysis['void_ratio']:.3f}, "
             + (f"μ* = {mu:.3f}" if mu is not None else "no μ*"))
ax.set_xlabel("x, mm")
ax.set_ylabel("y, mm")
fig.savefig(output, dpi=120, bbox_inches="tight")
print(f"wrote {output}")

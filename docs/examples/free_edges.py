"""A jersey relaxed with free edges: one relaxation, an oblique render and its centrelines'
projections, for docs/validation.md ("Free edges").

    PYTHONPATH=build/python /usr/bin/python3 docs/examples/free_edges.py [N] [OUT_DIR]

N × N loops (default 16; about 90 s for 16 × 16 on 2 cores), the default 20 tex cotton loop.
Writes OUT_DIR/free-jersey-oblique.png and OUT_DIR/free-jersey-sections.png (default docs/images)
and prints the relaxation's extent and curl.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import knitsim  # noqa: E402

n = int(sys.argv[1]) if len(sys.argv) > 1 else 16
out = Path(sys.argv[2]) if len(sys.argv) > 2 else Path("docs/images")

fabric = knitsim.Fabric(courses=n, wales=n, relax="physical", boundary="free")
relaxation = fabric.analyze()["relaxation"]
curl = relaxation["curl"]
print(f"{n} x {n}: converged {relaxation['converged']}, {relaxation['iterations']} iterations, "
      f"{relaxation['seconds']:.1f} s; {relaxation['width_mm']:.2f} x {relaxation['height_mm']:.2f} mm "
      f"(flat {n * relaxation['loop_width_mm']:.2f} x {n * relaxation['course_spacing_mm']:.2f}); "
      f"curl side {curl['side_mm']:+.2f}, top {curl['top_mm']:+.2f}, bottom {curl['bottom_mm']:+.2f} mm")

plt.imsave(out / "free-jersey-oblique.png", knitsim.render(fabric, width=800, height=560, camera="oblique"))

# The centrelines seen from the front (x-y), from below (x-z) and from the side (y-z), coloured by
# course: bottom courses blue, top courses red.
path = fabric.path()
xyz, course = path["xyz"], path["course"]
fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
for ax, (a, b), title in zip(axes, [(0, 1), (0, 2), (1, 2)],
                             ["front: x-y", "from below: x-z (+z the face)", "from the side: y-z"]):
    for i in range(n):
        pts = xyz[course == i]
        ax.plot(pts[:, a], pts[:, b], lw=0.7, color=plt.cm.coolwarm(i / max(1, n - 1)))
    ax.set_aspect("equal")
    ax.set_title(title)
    ax.set_xlabel("xyz"[a] + " (mm)")
    ax.set_ylabel("xyz"[b] + " (mm)")
fig.tight_layout()
fig.savefig(out / "free-jersey-sections.png", dpi=80)

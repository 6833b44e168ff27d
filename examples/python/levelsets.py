"""Level sets of the navigation function phi over the task plane at the goal's pan angle, the
edge of the visible set V, and a run's trajectory on top.

    PYTHONPATH=build/python python3 examples/python/levelsets.py --out levelsets.png
"""

import matplotlib.pyplot as plt
import numpy as np

import panservo
from example_args import arguments

args = arguments(__doc__, "scene", "assets/scenes/default.toml", "levelsets.png",
                 "a coarser grid (a smoke test)")

scene = panservo.load_scene(args.scene)
goal_p1, goal_p2 = scene.goal.p
n = 120 if args.quick else 400
p1, p2 = np.meshgrid(np.linspace(goal_p1 - 2.5, goal_p1 + 2.5, n),
                     np.linspace(goal_p2 - 2.5, -0.05, n))
phi = panservo.phi(scene, p1, p2, scene.goal.alpha)  # one call over the whole grid
trace = panservo.simulate(scene)

fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=120)
cs = ax.contourf(p1, p2, phi, levels=np.linspace(0, 1, 21), cmap="viridis")
ax.contour(p1, p2, phi, levels=[0.999], colors="w", linewidths=1.0)  # the edge of V
fig.colorbar(cs, ax=ax, label="phi (eq. 18)" if scene.nf.kind == "new" else "phi (eq. 17)")
ax.plot(trace["p1"], trace["p2"], color="tab:orange", lw=2, label="trajectory")
ax.plot(trace["p1"][0], trace["p2"][0], "o", color="tab:orange", label="start")
ax.plot(goal_p1, goal_p2, "*", color="tab:red", ms=14, label="goal")
ax.plot([-scene.beacon.half_spacing, 0, scene.beacon.half_spacing], [0, 0, 0], "ks",
        label="beacon")
ax.set_xlabel("p1 [m]")
ax.set_ylabel("p2 [m]")
ax.set_aspect("equal")
ax.set_title(f"phi at alpha = {scene.goal.alpha:g} rad; {trace['t'][-1]:.1f} s run")
ax.legend(loc="lower right", fontsize=8)
fig.tight_layout()
fig.savefig(args.out)
print(args.out)

"""The paper's Fig. 4 from Python: success rate against how loose the ground is, on good
traction and on shifting plastic sheets, both with the tripod gait (the preset
assets/sweeps/fig4.toml), and the paired difference between the two.

    PYTHONPATH=build/python python3 examples/python/fig4.py --out fig4.png
"""

import tomllib

import matplotlib.pyplot as plt
import numpy as np

import panservo
from example_args import arguments

args = arguments(__doc__, "preset", "assets/sweeps/fig4.toml", "fig4.png",
                 "3 levels and 6 starts (a smoke test)")

preset = tomllib.loads(args.preset.read_text())
key, values = preset["grid"][0].split("=")
levels = np.array([float(v) for v in values.split(",")])
if args.quick:
    levels = levels[[0, len(levels) // 2, -1]]
starts = 6 if args.quick else preset["starts"]

fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
converged = {}
for series in preset["series"]:
    scene = panservo.load_scene(args.preset.parent / series["scene"],
                                overrides=series.get("set", []))
    res = panservo.sweep(scene, grid={key: levels}, starts=starts, seeds=preset["seeds"],
                         seed=preset["seed"], tolerance=preset["tolerance"])
    c = res.cells
    rate = c["success_rate"]
    err = np.vstack([rate - c["success_lo95"], c["success_hi95"] - rate])
    ax.errorbar(c[key], rate, yerr=err, marker="o", capsize=3, label=series["name"])
    converged[series["name"]] = np.asarray(res.runs["converged"]).reshape(len(levels), -1)
    print(f"{series['name']}: {res.runs.rows} runs ({int(c['distinct_runs'].sum())} distinct), "
          f"success {np.round(rate, 2)}")
a, b = (converged[n] for n in preset["paired"])
print(f"paired, {preset['paired'][1]} minus {preset['paired'][0]}:",
      np.round(b.mean(axis=1) - a.mean(axis=1), 2))
ax.set_xscale("log")
ax.set_xlabel(f"{key} (inter-layer friction)")
ax.set_ylabel("success rate (95 % interval)")
ax.set_ylim(-0.05, 1.05)
ax.set_title(f"Fig. 4: {starts} distinct starts per level")
ax.legend(loc="lower right")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(args.out)
print(args.out)

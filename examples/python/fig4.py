"""The paper's Fig. 4 from Python: success rate against the strength of a random disturbance
force, on good traction and on shifting slabs (the preset assets/sweeps/fig4.toml).

    PYTHONPATH=build/python python3 examples/python/fig4.py --out fig4.png
"""

import argparse
import tomllib
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import panservo

ROOT = Path(__file__).resolve().parents[2]

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("--preset", default=ROOT / "assets" / "sweeps" / "fig4.toml", type=Path)
ap.add_argument("--out", default="fig4.png")
ap.add_argument("--quick", action="store_true", help="5 forces and 4 seeds (a smoke test)")
args = ap.parse_args()

preset = tomllib.loads(args.preset.read_text())
key, values = preset["grid"][0].split("=")
lo, hi, n = values.split(":")
forces = np.linspace(float(lo), float(hi), 5 if args.quick else int(n))
seeds = 4 if args.quick else preset["seeds"]

fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=120)
for series in preset["series"]:
    scene = panservo.load_scene(args.preset.parent / series["scene"])
    res = panservo.sweep(scene, grid={key: forces}, seeds=seeds, seed=preset["seed"],
                         tolerance=preset["tolerance"])
    c = res.cells
    rate = c["success_rate"]
    err = np.vstack([rate - c["success_lo95"], c["success_hi95"] - rate])
    ax.errorbar(c[key], rate, yerr=err, marker="o", capsize=3, label=series["name"])
    print(f"{series['name']}: {res.runs.rows} runs, success {np.round(rate, 2)}")
ax.set_xlabel(f"{key} [N]")
ax.set_ylabel("success rate (95 % interval)")
ax.set_ylim(-0.05, 1.05)
ax.set_title(f"Fig. 4: {seeds} seeds per force")
ax.legend(loc="lower left")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(args.out)
print(args.out)

"""The command line both examples take: the file they start from, the figure they write, and
--quick (a smaller run, for a smoke test)."""

import argparse
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def arguments(doc, name, default, out, quick_help):
    """Parses --NAME (a path, default ROOT/default), --out and --quick; doc's first line is the
    description."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--" + name, default=ROOT / default, type=Path)
    ap.add_argument("--out", default=out)
    ap.add_argument("--quick", action="store_true", help=quick_help)
    return ap.parse_args()

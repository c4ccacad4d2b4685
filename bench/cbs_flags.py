"""What each of the native core's techniques buys: a few benchmark cases (bench/cbs_peers.py's
maps, stay rule, a horizon that does not bind) solved with every technique on, then with each
one off. Prints seconds and high-level nodes per case and flag set ("-" where it did not prove
the optimum within the limit). Not run in CI.

    .venv/bin/python bench/cbs_flags.py --data DATA [--limit 20]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from cbs_peers import files, ours

CASES = [
    ("empty-32-32", 1, 80),
    ("random-64-64-10", 1, 60),
    ("warehouse-10-20-10-2-1", 1, 60),
    ("maze-32-32-2", 1, 20),
    ("room-32-32-4", 1, 30),
    ("den312d", 1, 30),
]
FLAGS = ["prioritize", "bypass", "wdg", "target", "corridor", "rectangle", "segment", "cg"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", type=Path, required=True)
    ap.add_argument("--limit", type=float, default=20.0)
    ap.add_argument("--memory-gb", type=float, default=8.0)
    args = ap.parse_args()
    configs = [("all on", {})] + [(f"no {f}", {f: 0}) for f in FLAGS]
    print(f"{'case':34}" + "".join(f"{name:>16}" for name, _ in configs))
    for name, scen_no, k in CASES:
        map_, scen = files(args.data, name, scen_no)
        cells = []
        for _, flags in configs:
            got = ours(map_, scen, k, args.limit, args.memory_gb, json.dumps(flags)) or {}
            if got.get("status") == "optimal":
                cells.append(f"{got['native_s']:7.3f}s {got['nodes']:>6}")
            else:
                cells.append("-")
        print(f"{f'{name} s{scen_no} k{k}':34}" + "".join(f"{c:>16}" for c in cells), flush=True)


if __name__ == "__main__":
    main()

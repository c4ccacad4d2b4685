"""LaCAM's plans for the real-floor benchmark: bench/real/plans/lacam-<map>-<scen>-N<n>.txt.

    python bench/plans.py                     # the plans bench/real.py's default run needs (committed)
    python bench/plans.py --scens 1 2 3 --agents 100 200   # more: every scenario at 100 and 200 agents
    python bench/plans.py --missing           # which plans of the selection are not here; makes none

Each plan is LaCAM's (Okumura, AAAI 2023; ../shared/peers/README.md) for the first n agents of the
scenario, in its own result format (mmapf-ql reads it as it is):

    lacam -m bench/real/MAP.map -i bench/real/MAP-SCEN.scen -N n -s SEED -v 1 -o FILE

with seed 0, and where LaCAM does not solve that within its 10 s, seeds 1, 2, ... (``--seeds``) in
turn; the file's ``seed=`` line says which. A plan already here is kept (``--force`` makes it
again): committed plans stay the same, and so do the questions drawn from them. The selection
options are bench/real.py's (``--maps``, ``--scens``, ``--agents``).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import cases


def solved(path: Path) -> bool:
    return path.is_file() and cases.lacam_header(path).get("solved") == "1"


def make(
    name: str, scen: str, n: int, lacam: str, seeds: tuple[int, ...] = (0, 1, 2, 3), force: bool = False
) -> Path | None:
    """The plan's file, made by LaCAM if it is not here; None if no seed solved it."""
    target = cases.Case(name, scen, n).plan_file
    if solved(target) and not force:
        return target
    case = cases.Case(name, scen, n)
    for seed in seeds:
        with tempfile.TemporaryDirectory() as tmp:
            out = Path(tmp) / "result.txt"
            cmd = [lacam, "-m", str(case.map_file), "-i", str(case.scen_file), "-N", str(n), "-s", str(seed)]
            done = cases.run_limited([*cmd, "-v", "1", "-o", str(out)], 60, cases.MEMORY_GB)
            said = (done.stdout.strip().splitlines() or [""])[0]
            if done.code == 0 and solved(out):
                target.parent.mkdir(parents=True, exist_ok=True)
                target.write_text(out.read_text())
                print(f"{target.name}: seed {seed}, {said}", flush=True)
                return target
            print(f"{target.name}: seed {seed} did not solve it ({said or why(done)})", flush=True)
    return None


def why(done: cases.Run) -> str:
    return "killed" if done.code is None else f"exit code {done.code}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--maps", nargs="*")
    p.add_argument("--scens", nargs="*")
    p.add_argument("--agents", nargs="*", type=int)
    p.add_argument(
        "--lacam", default=cases.find_peer("lacam"), help="LaCAM binary (default: ../shared/peers/bin/lacam)"
    )
    p.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2, 3], help="tried in this order (default 0 1 2 3)")
    p.add_argument("--force", action="store_true", help="make plans that are here again")
    p.add_argument("--missing", action="store_true", help="list the plans that are not here; make none")
    args = p.parse_args(argv)
    wanted = dict.fromkeys((c.map, c.scen, c.agents) for c in cases.case_list(args.maps, args.scens, args.agents))
    if args.missing:
        gone = [cases.Case(*w).plan_file.name for w in wanted if not solved(cases.Case(*w).plan_file)]
        print("\n".join(gone) or "every plan is here")
        return 1 if gone else 0
    if not args.lacam:
        sys.exit("no LaCAM binary: give --lacam (../shared/peers/README.md builds one)")
    failed = [w for w in wanted if make(*w, args.lacam, tuple(args.seeds), args.force) is None]
    for name, scen, n in failed:
        print(f"no plan for {name} {scen} N{n}: LaCAM solved it with none of the seeds {args.seeds}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())

"""The ``mmapf-ql`` command line: one subcommand per job, bad input → message + exit 2.
parser.py declares the commands and their flags; instances.py, scripts.py and servers.py run
them (on an instance, on questions, as servers); common.py holds what they share."""

from __future__ import annotations

import os
import sys

from mmapf_ql.cli.common import EXIT_INPUT, EXIT_OK
from mmapf_ql.cli.parser import build_parser
from mmapf_ql.errors import InputError

SERVERS = ("daemon", "serve")
"""Long-running commands: many clients' work in one process, no address-space cap (a client's
request that runs out of memory is answered with an error; the others go on)."""


def main(argv: list[str] | None = None) -> int:
    """Run the command the arguments name; a bad input is one line on stderr, not a traceback.
    The memory limit bounds the whole process (mmapf_ql/memory_limit.py); run as the command line
    (``argv`` None), its address space is capped too."""
    from mmapf_ql import memory_limit

    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command in SERVERS:
            return args.run(args)
        limit = getattr(args, "memory_limit", None)
        if limit is not None and not (isinstance(limit, float) and 1 <= limit <= memory_limit.RAM_MB):
            raise InputError(
                f"--memory-limit is a number of megabytes from 1 to {memory_limit.RAM_MB:,} (this machine's), not {limit:g}"
            )
        # Ray's own processes (raylet, the object store) reserve far more address space than they use
        with memory_limit.limited(limit, address_space=argv is None and not getattr(args, "ray", None)):
            return args.run(args)
    except InputError as exc:
        print(f"mmapf-ql: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except MemoryError as exc:
        print(f"mmapf-ql: {memory_limit.out_of_memory(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("\nmmapf-ql: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): not an error worth a traceback
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (stdout for the rest of the process: never closed)
        return EXIT_OK

"""The ``mmapf-ql`` command line: one subcommand per job, bad input → message + exit 2.
parser.py declares the commands and their flags; instances.py, scripts.py and servers.py run
them (on an instance, on questions, as servers); common.py holds what they share."""

from __future__ import annotations

import os
import sys

from mmapf_ql.cli.common import EXIT_INPUT, EXIT_OK
from mmapf_ql.cli.parser import build_parser
from mmapf_ql.errors import InputError


def main(argv: list[str] | None = None) -> int:
    """Run the command the arguments name; a bad input is one line on stderr, not a traceback."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except InputError as exc:
        print(f"mmapf-ql: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("\nmmapf-ql: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`| head`): not an error worth a traceback
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (stdout for the rest of the process: never closed)
        return EXIT_OK

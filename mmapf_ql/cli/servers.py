"""The long-running commands: ``daemon`` (msgpack-RPC on a Unix socket) and ``serve`` (the
language server)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mmapf_ql.cli.common import EXIT_OK
from mmapf_ql.errors import InputError


def cmd_daemon(args: argparse.Namespace) -> int:
    import asyncio

    from mmapf_ql.pipe.daemon import serve

    _log_to_stderr(args.log_level)
    try:
        asyncio.run(
            serve(
                Path(args.socket),
                ready=lambda: print(f"mmapf-ql daemon listening on {args.socket}", file=sys.stderr, flush=True),
            )
        )
    except KeyboardInterrupt:
        pass
    except OSError as exc:
        raise InputError(f"cannot listen on {args.socket}: {exc.strerror or exc}") from None
    return EXIT_OK


def cmd_serve(args: argparse.Namespace) -> int:
    from mmapf_ql.lsp.app import build_server
    from mmapf_ql.lsp.token import tcp_token
    from mmapf_ql.lsp.transport import serve_stdio, serve_tcp

    # stdout carries protocol messages only: anything printed by mistake goes to stderr
    protocol_out = sys.stdout.buffer
    sys.stdout = sys.stderr
    _log_to_stderr(args.log_level)
    if args.tcp:
        host, _, port = args.tcp.rpartition(":")
        host = host or "127.0.0.1"
        if not (port.isascii() and port.isdigit() and len(port) <= 5):
            raise InputError(f"--tcp takes HOST:PORT with a port from 1 to 65535, not {args.tcp!r}")
        token, where = tcp_token(args.token_file)
        try:
            serve_tcp(
                build_server(),
                host,
                int(port),
                token,
                ready=lambda bound: print(
                    f"mmapf-ql: listening on {host}:{bound}; clients authenticate with the token {where}",
                    file=sys.stderr,
                    flush=True,
                ),
            )
        except (ValueError, OSError) as exc:
            raise InputError(f"--tcp {args.tcp}: {exc}") from None
    else:
        server = build_server()
        serve_stdio(server, sys.stdin.buffer, protocol_out)
    return EXIT_OK


def _log_to_stderr(level: str) -> None:
    """Both servers log to stderr (the language server's stdout is the protocol's) at --log-level."""
    import logging

    logging.basicConfig(
        stream=sys.stderr,
        level=getattr(logging, level.upper()),
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
    )

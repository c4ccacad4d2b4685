"""Query scripts piped through a long-lived daemon over msgpack-RPC on a Unix socket: the
daemon that keeps groundings and answers warm (daemon.py), its client (client.py) and the
framing both speak (rpc.py)."""

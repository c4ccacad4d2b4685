"""Query scripts piped through a long-lived daemon over msgpack-RPC on a Unix socket."""

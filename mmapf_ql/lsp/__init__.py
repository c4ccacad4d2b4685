"""The language server for query scripts (``mmapf-ql serve``), built on pygls 2: the server and
its documents' sessions (server.py, documents.py), the document events fanned out to the
features (sync.py), and one module per feature (diagnostics, hover, lenses, completion, ...)."""

"""The language server for query scripts (``mmapf-ql serve``), built on pygls 2."""

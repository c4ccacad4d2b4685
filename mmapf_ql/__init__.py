"""mmapf-ql: explanations for multi-modal multi-agent path finding plans."""

__version__ = "0.1.0"

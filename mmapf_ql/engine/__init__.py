"""The explanation engine: the paper's Algorithm 1 over a session's hypothetical state."""

from mmapf_ql.engine.answer import Answer, Counterfactual, Stats
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.session import Session

__all__ = ["Answer", "Counterfactual", "Session", "SessionOptions", "Stats"]

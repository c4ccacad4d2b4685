"""The explanation engine: a session's hypothetical state (session.py), the paper's Algorithm 1
over it (explain.py, narrate.py, answer.py), and the strategy that picks which program answers
each solve (strategy.py: the horizon program, native.py's core, bounded/'s cost-bounded programs)."""

from mmapf_ql.engine.answer import Answer, Counterfactual, Stats
from mmapf_ql.engine.options import SessionOptions
from mmapf_ql.engine.session import Session

__all__ = ["Answer", "Counterfactual", "Session", "SessionOptions", "Stats"]

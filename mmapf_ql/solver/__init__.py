"""clingo programs grounded once and solved many times: the facts of a grounding and its key,
the Control, the codec between plans and symbols, a grounded program's solve calls, and the
pool of warm programs a process shares."""

from mmapf_ql.solver.codec import QueryPart
from mmapf_ql.solver.key import Bounds, ProgramKey
from mmapf_ql.solver.pool import ProgramPool
from mmapf_ql.solver.program import GroundedProgram, Progress, Search, solve_instance
from mmapf_ql.solver.result import SolveResult

__all__ = [
    "Bounds",
    "GroundedProgram",
    "ProgramKey",
    "ProgramPool",
    "Progress",
    "QueryPart",
    "Search",
    "SolveResult",
    "solve_instance",
]

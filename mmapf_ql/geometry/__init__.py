"""The geometry of a floor: distances, an agent's shortest tours, its windows (where it can be
and when), and the facts behind the encoding's redundant constraints. Other agents are
ignored throughout, so nothing here cuts off a plan the rules allow."""

from mmapf_ql.geometry.floor import Geometry, among, geometry, tour_lengths
from mmapf_ql.geometry.graph import UNREACHABLE
from mmapf_ql.geometry.windows import Span

__all__ = ["UNREACHABLE", "Geometry", "Span", "among", "geometry", "tour_lengths"]

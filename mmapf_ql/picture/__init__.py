"""Pictures of floors, plans and answers: SVG for files and hovers, HTML for the animated view."""

from mmapf_ql.picture.animate import animation_html
from mmapf_ql.picture.figures import answer_svg, plan_svg

__all__ = ["animation_html", "answer_svg", "plan_svg"]

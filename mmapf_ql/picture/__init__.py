"""Pictures of floors, plans and answers: the floor laid out (layout.py), its panels drawn as SVG
(draw.py, svg.py), an answer's figures side by side (figures.py), and the animated HTML view
(animate.py) in the frame every page shares (page.py)."""

from mmapf_ql.picture.animate import animation_html
from mmapf_ql.picture.figures import answer_svg, plan_svg

__all__ = ["animation_html", "answer_svg", "plan_svg"]

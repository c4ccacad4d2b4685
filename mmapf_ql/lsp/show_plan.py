"""The mmapf-ql.showPlan command: the picture of the answer to the question on a line (solved if
need be, with progress and cancellation as every solve), or of the current plan. It writes the
SVG and the animated HTML view to the server's picture folder and returns their paths; the VS
Code extension shows the HTML beside the script, other editors open the SVG."""

from __future__ import annotations

import attrs

from mmapf_ql.engine.answer import Answer
from mmapf_ql.errors import InputError
from mmapf_ql.lsp.documents import Document
from mmapf_ql.lsp.params import ShowPlanArguments
from mmapf_ql.lsp.pictures import Pictures
from mmapf_ql.lsp.requests import question_at, replayed, run, session_before
from mmapf_ql.lsp.server import SHOW_PLAN_COMMAND, MmqServer
from mmapf_ql.model import Instance, Plan
from mmapf_ql.picture import animation_html, answer_svg, plan_svg
from mmapf_ql.picture.focus import Focus, answer_focus
from mmapf_ql.query import print_query


@attrs.define
class ShownPlan:
    title: str
    svg: str
    """The absolute path of the SVG."""
    html: str | None
    """The absolute path of the animated view (None when there is no plan to animate)."""


def animated_plan(answer: Answer) -> Plan | None:
    """The plan the animation plays: the alternative, else the plan the question was about, else
    the first plan a counterfactual shows (QU: the plan that solves the instance)."""
    if answer.alternative is not None:
        return answer.alternative.plan
    shown = [answer.current, answer.solution] + [c.plan for c in answer.counterfactuals]
    return next((plan for plan in shown if plan is not None), None)


def _shown(
    pictures: Pictures, instance: Instance, title: str, svg: str, plan: Plan | None, focus: Focus | None = None
) -> ShownPlan:
    html = pictures.write(animation_html(instance, plan, title, focus), ".html") if plan is not None else None
    return ShownPlan(title, str(pictures.write(svg, ".svg")), str(html) if html else None)


def answer_picture(pictures: Pictures, doc: Document, line: int) -> ShownPlan:
    steps = replayed(doc, line)
    step = steps[-1] if steps and steps[-1].entry.line == line else None
    if step is None or step.output is None or step.session is None:
        raise InputError(f"line {line} could not be evaluated")
    if step.output.error is not None:
        raise step.output.error
    answer = step.output.answer
    assert answer is not None
    title = f"{answer.type}: {answer.query} → {answer.outcome}"
    instance = step.session.instance
    focus = answer_focus(instance, answer)  # the animation focuses as the picture does
    return _shown(pictures, instance, title, answer_svg(instance, answer).svg, animated_plan(answer), focus)


def current_picture(pictures: Pictures, doc: Document) -> ShownPlan:
    session = session_before(doc, None)
    plan = session.current_plan()
    instance = session.instance
    title = f"{instance.name or 'instance'}: the current plan" if plan else f"{instance.name}: no current plan"
    return _shown(pictures, instance, title, plan_svg(instance, plan, title).svg, plan)


def register(server: MmqServer, pictures: Pictures) -> None:
    @server.command(SHOW_PLAN_COMMAND)
    async def show_plan(ls: MmqServer, args: ShowPlanArguments) -> ShownPlan:
        """``[{"uri": <script>, "line": <0-based line or null>}]``."""
        doc = ls.document(args.uri)
        if args.line is None:
            return await run(ls, doc, lambda: current_picture(pictures, doc), "Solving")
        line = args.line + 1
        query = question_at(doc, line)
        shown = await run(ls, doc, lambda: answer_picture(pictures, doc, line), f"Explaining: {print_query(query)}")
        ls.answered()
        return shown

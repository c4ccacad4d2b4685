"""Explanations in plain English, in the paper's voice, and the text form of an answer."""

from __future__ import annotations

from dataclasses import dataclass

from mmapf_ql.constraints import GROUP
from mmapf_ql.engine.answer import Answer, Counterfactual
from mmapf_ql.formats.plans import plan_table
from mmapf_ql.model import Cost, Name, Plan, Violation
from mmapf_ql.query.ast import Query
from mmapf_ql.vocabulary import Comparison, Group, Objective, Outcome, ProgramKind, Stop
from mmapf_ql.wording import describe_violations, join_clauses

_QUALITY = {Comparison.SAME: "as good", Comparison.BETTER: "better", Comparison.WORSE: "worse"}
_COST_WORDS = (("sum_of_costs", "sum of costs"), ("makespan", "makespan"), ("charges", "charges"))


def _consequences(cf: Counterfactual) -> str:
    return describe_violations(cf.violations, would=True)


def _groups(relevant: frozenset[Group]) -> str:
    return join_clauses([GROUP[g].words for g in sorted(relevant)])


def cost_change(new: Cost, old: Cost, objective: Objective) -> str:
    """The first level of the objective where two costs differ, in words ("sum of costs 9 instead of 7")."""
    order = _COST_WORDS if objective == Objective.SOC else (_COST_WORDS[1], _COST_WORDS[2], _COST_WORDS[0])
    for field, words in order:
        a, b = getattr(new, field), getattr(old, field)
        if a != b:
            return f"{words} {a} instead of {b}"
    return ""


def _third_person(phrase: str) -> str:
    """ "visit 7 rather than 6" -> "visits 7 rather than 6"; "not visit 10" -> "does not visit 10"."""
    if phrase.startswith("not "):
        return f"does {phrase}"
    verb, _, rest = phrase.partition(" ")
    return f"{verb}s {rest}" if rest else f"{verb}s"


def _more(new: Cost, old: Cost, objective: Objective) -> str:
    """How much more the first differing level of the objective costs: "2 more", "1 more charge"."""
    first = (new.sum_of_costs - old.sum_of_costs) if objective == Objective.SOC else (new.makespan - old.makespan)
    if first:
        return f"{first} more"
    extra = new.charges - old.charges
    return f"{extra} more charge{'s' if extra != 1 else ''}"


def _foil(answer: Answer, query: Query, options) -> str:
    """SEMANTICS.md 6's questions (what did not happen, rather than, a foil path): what the agent
    does, and why not the foil: what the best plan with the foil costs, or what it would break."""
    words = query.words()
    agent = f"Agent {query.agent}"
    did = _third_person(query.kind.observation.format(**words))
    foil = query.kind.denial.format(**words)
    stopped = stopped_at(answer, options)
    if answer.outcome == Outcome.NECESSARY:
        return _necessary(answer, query, f"{agent} {did} because no plan can {foil}", stopped)
    if answer.outcome != Outcome.ALTERNATIVE:
        return f"No answer: the search stopped at {stopped} before it found a plan or proved there is none.{gap_sentence(answer)}"
    alt, current = answer.alternative, answer.current
    assert alt is not None and current is not None  # explain() sets both with the outcome
    change = cost_change(alt.cost, current.cost, options.objective)
    if alt.plan == current:
        return f"Actually, in the current plan agent {query.agent} does {foil}, and no plan is better: it is the alternative."
    if alt.comparison == Comparison.WORSE:
        cond = "the best plan that does costs" if query.type.startswith("QN") or query.type == "QF2" else ""
        reason = cond or f"with {_foil_words(query)} the best plan costs"
        text = (
            f"{agent} {did} because {reason} {_more(alt.cost, current.cost, options.objective)} ({change}); here it is."
        )
        if not answer.optimal:
            text += (
                f" {'A better one may exist' if not answer.comparison_proven else 'Every such plan is worse'}: that this"
                f" one is the best is not proven (the search stopped at {stopped}).{gap_sentence(answer)}"
            )
        return text
    quality = (
        "as good as the current one" if alt.comparison == Comparison.SAME else f"better than the current one ({change})"
    )
    text = f"{agent} could {foil} with a plan {quality}; here it is."
    if not answer.optimal:
        text += f" That none is better is not proven (the search stopped at {stopped}).{gap_sentence(answer)}"
    return text


def _foil_words(query: Query) -> str:
    """What "rather than" names, as "with ..." says it."""
    match query.type:
        case "QR1":
            return str(query.foil)
        case "QR2":
            return f"the move to {query.foil}"
        case "QR3":
            return f"the move to {query.foil} at step {query.time}"
        case "QR4":
            return f"the charge at {query.foil}"
        case "QR5":
            return f"the arrival by step {query.foil}"
    return "it"


def narrate(answer: Answer, query: Query, options) -> str:
    if not query.kind.paper:
        return _foil(answer, query, options)
    words = query.words()
    observation = query.kind.observation.format(**words)
    agent = f"agent {query.agent}"
    stopped = stopped_at(answer, options)
    match answer.outcome:
        case Outcome.ALTERNATIVE:
            alt, current = answer.alternative, answer.current
            assert alt is not None and current is not None  # explain() sets both with the outcome
            if alt.plan == current:
                return (
                    f"Actually, {agent} does not {observation} in the current plan, and no plan is better: "
                    "the current plan is the alternative."
                )
            quality = _QUALITY[alt.comparison]
            change = cost_change(alt.cost, current.cost, options.objective)
            text = (
                f"Actually, {agent} does not have to {observation}. Here is an alternative plan that is "
                f"{quality}{f' ({change})' if change else ''}."
            )
            if answer.optimal:
                return text
            if alt.comparison == Comparison.WORSE and not answer.comparison_proven:
                found = "A better one may exist: that this one is the best is not proven"
            elif alt.comparison == Comparison.WORSE:
                found = (
                    "Every plan without that is worse than the current one, but that this one is the best is not proven"
                )
            else:
                found = f"So a plan {'better than' if alt.comparison == Comparison.BETTER else 'at least as good as'} the current one exists; that none is better is not proven"
            return f"{text} {found} (the search stopped at {stopped}).{gap_sentence(answer)}"
        case Outcome.NECESSARY:
            return _necessary(answer, query, f"{agent[0].upper()}{agent[1:]} has to {observation}", stopped)
        case Outcome.SOLVABLE:
            return "The instance has a solution; here is " + (
                "an optimal plan."
                if answer.optimal
                else f"a plan (not proven optimal: the search stopped at {stopped})."
            )
        case Outcome.NO_SOLUTION:
            return no_solution(answer, stopped)
    return f"No answer: the search stopped at {stopped} before it found a plan or proved there is none.{gap_sentence(answer)}"


def stopped_at(answer: Answer, options) -> str:
    """What cut the answer's search, in words."""
    if answer.stats.stopped == Stop.MEMORY:
        return "the memory budget (the program it needed was too large to ground)"
    limit = options.time_limit
    return f"the question's budget of {limit:g} s" if limit else "an interruption"


def gap_sentence(answer: Answer) -> str:
    """What the bounds of the first unproven search say, as a sentence (with a space before it)."""
    gap = answer.gap
    if gap is None:
        return ""
    if gap.level == "violations":
        need = (
            f"At least {gap.lower} violation{'s' if gap.lower != 1 else ''} {'are' if gap.lower != 1 else 'is'} needed"
        )
        return f" {need}" + (f"; the plan found has {gap.upper}." if gap.upper is not None else ".")
    words = "sum of costs" if gap.level == "sum_of_costs" else "makespan"
    if gap.upper is None:
        return f" No plan has a {words} below {gap.lower}."
    if gap.upper <= gap.lower:
        return f" Its {words} ({gap.upper}) is proven the least possible."
    percent = gap.percent
    within = f"within {percent:.1f} % of the best possible: " if percent is not None else ""
    return f" Its {words} of {gap.upper} is {within}no plan has one below {gap.lower}."


def _necessary(answer: Answer, query: Query, subject: str, stopped: str) -> str:
    current = [c for c in answer.counterfactuals if c.program == ProgramKind.CURRENT_PLAN]
    others = [c for c in answer.counterfactuals if c.program == ProgramKind.ANY_PLAN]
    relaxed = _groups(query.kind.relevant)
    sentences = []
    if current:
        cf = current[0]
        if cf.plan is None and not cf.proven:
            sentences.append(
                f"Whether the current plan can do without it is not known: the search stopped at "
                f"{stopped} before it found a revision or proved there is none."
            )
        elif cf.plan is None:
            sentences.append(
                f"{subject} in the current plan: without it, the current plan cannot be carried "
                f"out even when {relaxed} may be violated."
            )
        elif cf.violations:
            sentences.append(f"{subject} in the current plan; otherwise {_consequences(cf)}.")
    found = [c for c in others if c.plan is not None]
    if not found:
        if others and not others[0].proven:
            tail = (
                f"no plan was found even when {relaxed} may be violated before the search stopped at "
                f"{stopped}, so no reason is proven."
            )
        else:
            tail = f"no plan exists even when {relaxed} may be violated, so these constraints do not explain it."
        sentences.append(f"Also, {tail}" if current else f"{subject}: {tail}")
        return " ".join(sentences)
    options = ", or ".join(_consequences(c) for c in found)
    if current:
        sentences.append(f"With another plan, {options}.")
    else:
        sentences.append(f"{subject}; otherwise {options}.")
    if not found[0].proven:
        sentences.append(
            f"These are the fewest violations found before the search stopped at {stopped}; "
            f"that fewer are impossible is not proven.{gap_sentence(answer)}"
        )
    return " ".join(sentences)


def no_solution(answer: Answer, stopped: str) -> str:
    """QU's explanation of an instance without a solution: what breaks, which obstacles to remove."""
    hard = [c for c in answer.counterfactuals if c.program == ProgramKind.OBSTACLES_HARD]
    only = [c for c in answer.counterfactuals if c.program == ProgramKind.OBSTACLES_ONLY]
    parts = []
    reasons = [c for c in hard if c.plan is not None]
    if reasons:
        parts.append("There is no solution because " + ", or because ".join(_consequences(c) for c in reasons))
    elif any(not c.proven for c in hard):
        parts.append(
            "There is no solution; no reason was found before the search stopped at "
            f"{stopped} (collisions, missed waypoints and goals or an empty battery may still explain it)"
        )
    else:
        parts.append(
            "There is no solution, and not even allowing collisions, missed waypoints and goals "
            "or an empty battery gives one"
        )
    removals = []
    for c in only:
        if c.plan is not None:
            cells = sorted({v.location for v in c.violations}, key=str)
            phrase = ("the obstacle at " if len(cells) == 1 else "the obstacles at ") + join_clauses(
                [str(x) for x in cells]
            )
            if phrase not in removals:
                removals.append(phrase)
    if removals:
        parts.append(f"removing {' (or '.join(removals)}{')' * (len(removals) - 1)} would allow one")
    elif any(not c.proven for c in only):
        parts.append(f"whether removing obstacles would help is not known (the search stopped at {stopped})")
    elif only:
        parts.append("removing obstacles would not help")
    return "; ".join(parts) + "."


def differences(plan: Plan, reference: Plan | None) -> list[tuple[Name, int]]:
    """(agent, T) wherever ``plan`` puts an agent elsewhere than ``reference`` does."""
    if reference is None:
        return []
    marks = []
    for p in plan:
        other = reference.of(p.agent) if p.agent in {q.agent for q in reference} else None
        for t, x in enumerate(p.path):
            if other is None or other.at(t) != x:
                marks.append((p.agent, t))
    return marks


@dataclass(frozen=True)
class Shown:
    """A plan an answer shows, as a table in text (``title``) and as a panel in pictures
    (``caption``), its notable steps marked: what differs from the current plan, or where a
    constraint breaks."""

    title: str
    caption: str
    plan: Plan
    marks: tuple[tuple[Name, int], ...] = ()
    violations: tuple[Violation, ...] = ()


def _alternative_titles(answer: Answer) -> tuple[str, str]:
    """What an answer's alternative is called: a plan for the question, the changed floor's new
    plan (a what-if), the foil itself (QF1), the plan with the changes (QM)."""
    kind = str(answer.type)
    comparison = answer.alternative.comparison if answer.alternative else ""
    if kind.startswith("WI"):
        return "The new plan on the changed floor (* differs from the current plan):", f"New plan ({comparison})"
    if kind == "QF1":
        return "The foil plan (* differs from the current plan):", f"Foil plan ({comparison})"
    if kind.startswith("QM") and answer.changes:
        return "The plan with the changes (* differs from the current plan):", f"With the changes ({comparison})"
    if kind.startswith("QM"):
        return "A plan on the floor as it is (* differs from the current plan):", f"No change needed ({comparison})"
    return "Alternative plan (* differs from the current plan):", f"Alternative plan ({comparison})"


def _counterfactual_titles(answer: Answer, cf: Counterfactual) -> tuple[str, str]:
    if cf.program == ProgramKind.FOIL_PLAN:
        return "The foil plan (* marks a violation):", "Foil plan (invalid)"
    if str(answer.type).startswith("WI") and cf.program == ProgramKind.CURRENT_PLAN:
        return "The current plan on the changed floor (* marks what it breaks):", "Current plan, changed floor"
    return f"Counterfactual ({cf.program}; * marks a violation):", f"Counterfactual ({cf.program})"


def shown_plans(answer: Answer) -> list[Shown]:
    shown = []
    if answer.alternative:
        alt = answer.alternative
        title, caption = _alternative_titles(answer)
        shown.append(Shown(title, caption, alt.plan, tuple(differences(alt.plan, answer.current))))
    if answer.solution:
        shown.append(Shown("A plan:", "A plan", answer.solution))
    for cf in answer.counterfactuals:
        if cf.plan is not None and cf.violations:
            marks = tuple((a, v.time) for v in cf.violations for a in v.agents if v.time is not None)
            title, caption = _counterfactual_titles(answer, cf)
            shown.append(Shown(title, caption, cf.plan, marks, cf.violations))
    return shown


def plan_blocks(answer: Answer) -> list[tuple[str, str]]:
    """The plans an answer shows, as (title, Fig. 1 table) pairs, the notable cells marked."""
    return [(s.title, plan_table(s.plan, list(s.marks))) for s in shown_plans(answer)]


def render_answer(answer: Answer) -> str:
    """The text form for a terminal: the explanation, the plans as tables, the solver stats."""
    head = f"? {answer.query}  [{answer.type}: {answer.outcome}" + (
        f", {answer.alternative.comparison}]" if answer.alternative else "]"
    )
    out = [head, answer.explanation]
    for title, table in plan_blocks(answer):
        out += ["", title, table]
    s = answer.stats
    calls = f"{s.calls} solver call" + ("s" if s.calls != 1 else "")
    out += [
        "",
        f"({calls}, {s.models} models, {s.seconds:.2f} s" + ("" if answer.optimal else ", not proven optimal") + ")",
    ]
    return "\n".join(out)

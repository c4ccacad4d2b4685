"""Exact optima on large floors: cost-bounded programs, and the certificates that make them exact.

On the paper's floors the horizon program (every agent wherever it can get within the horizon)
is small, and one warm grounding answers every question. On a real floor (thousands of cells,
tens of agents, a loose horizon) it is gigabytes. A bounded program caps each agent's plan
length and keeps it in the window that cap allows. It is a restriction of the horizon program,
so its optimum is the horizon program's whenever every plan that could beat it lies inside:
that is what each search proves before it answers "optimal" (hard.py for Π and Π_h, relaxed.py
and budgets.py for Π_w, programs.py for the plumbing). Where it cannot within the time limit or
the memory budget, it answers with the best plan it found, not proven optimal.
"""

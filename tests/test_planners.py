"""The planners' own files: EECBS and MAPF-LNS2 paths, PIBT2 and LaCAM3 results, MAPF Tracker
solutions. Each is read against its instance (the scenario's agents in order) from a real file the
real planner wrote (tests/data/README.md says how each was made), told by its content, refused
with file, line and column where it does not fit, and a planted collision is what `check` finds.
asprilo's files are in tests/test_asprilo.py; the round trip through every format in
tests/test_convert.py."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import pytest

from conftest import DATA, ROOT, run_cli
from mmapf_ql.check import check_plan
from mmapf_ql.errors import InputError
from mmapf_ql.formats import load_instance
from mmapf_ql.formats.eecbs import looks_like_eecbs, plan_from_eecbs, plan_to_eecbs
from mmapf_ql.formats.lacam import plan_from_lacam
from mmapf_ql.formats.plans import load_plan, planner_format
from mmapf_ql.formats.tracker import looks_like_tracker, plan_from_tracker, plan_to_tracker

REAL = ROOT / "bench" / "real"
PLANNERS = DATA / "planners"
EECBS10 = PLANNERS / "eecbs-random-32-32-10-random-1-N10.txt"
TRACKER10 = PLANNERS / "tracker-random-32-32-10-random-1-N10"
LACAM10 = REAL / "plans" / "lacam-random-32-32-10-random-1-N10.txt"


def movingai(name: str, agents: int, horizon: int = 300, scen: str = "random-1"):
    map_path = REAL / f"{name}.map"
    if not map_path.is_file():
        pytest.skip(f"bench/real/{name}.map is not on this branch (the benchmark branch adds it)")
    return load_instance(map_path, scen=REAL / f"{name}-{scen}.scen", agents=agents, horizon=horizon)


@pytest.fixture(scope="module")
def random10():
    return movingai("random-32-32-10", 10, 60)


def tracker_from_eecbs(text: str) -> list[str]:
    """MAPF Tracker strings from EECBS's (row, column) paths, written here from the tracker's
    format document alone (d: the row grows; runs of two or more as <n><move>), not by mmapf-ql."""
    out = []
    for line in text.splitlines():
        cells = [(int(r), int(c)) for r, c in re.findall(r"\((\d+),(\d+)\)", line)]
        step = {(1, 0): "d", (-1, 0): "u", (0, 1): "r", (0, -1): "l", (0, 0): "w"}
        moves = "".join(step[(r1 - r0, c1 - c0)] for (r0, c0), (r1, c1) in itertools.pairwise(cells))
        runs = (m.group() for m in re.finditer(r"(.)\1*", moves))
        out.append("".join(run if len(run) == 1 else f"{len(run)}{run[0]}" for run in runs))
    return out


# ---- EECBS and MAPF-LNS2 ------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name,agents,cost,file",
    [
        ("random-32-32-10", 10, 232, "eecbs-random-32-32-10-random-1-N10.txt"),
        ("random-32-32-10", 20, 474, "eecbs-random-32-32-10-random-1-N20.txt"),
        ("warehouse-10-20-10-2-1", 8, 489, "eecbs-warehouse-10-20-10-2-1-random-1-N8.txt"),  # 161 x 63
        ("den312d", 5, 380, "eecbs-den312d-random-1-N5.txt"),  # 65 x 81
    ],
)
def test_eecbs_paths_are_the_scenarios_agents_and_cost_what_eecbs_said(name, agents, cost, file):
    instance = movingai(name, agents)
    plan = load_plan(PLANNERS / file, instance)
    assert [p.agent for p in plan] == [a.id for a in instance.agents]
    assert check_plan(instance, plan) == []
    assert plan.cost.sum_of_costs == cost  # EECBS printed "Succeed,<cost>,..." (tests/data/README.md)
    assert plan_from_eecbs(plan_to_eecbs(plan, instance), instance) == plan


def test_mapf_lns2_writes_no_space_after_the_colon_and_reads_the_same(random10):
    text = EECBS10.read_text()
    lns2 = text.replace(": (", ":(")
    assert lns2 != text and lns2.startswith("Agent 0:(6,11)->")
    assert plan_from_eecbs(lns2, random10) == plan_from_eecbs(text, random10)
    assert plan_to_eecbs(plan_from_eecbs(text, random10), random10, space=False) == lns2


def test_eecbs_rows_are_rows(random10):
    """Agent 0 of the scenario starts at x 11, y 6: EECBS writes (6,11), row first."""
    plan = plan_from_eecbs(EECBS10.read_text(), random10)
    assert random10.grid.coords(plan.of(1).path[0]) == (7, 12)  # 1-based (row, column)
    assert plan.of(1).path[0] == random10.agents[0].start


def test_eecbs_is_told_by_its_content(random10, write):
    text = EECBS10.read_text()
    assert looks_like_eecbs(text) and planner_format(text) == "eecbs"
    assert not looks_like_eecbs(LACAM10.read_text())
    for name in ("paths.txt", "paths", "paths.log"):
        assert load_plan(write(name, text), random10) == plan_from_eecbs(text, random10)


# line numbers and texts of a 3-agent file on the tiny floor below
TINY_MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n...@\nW...\n"
TINY_SCEN = (
    "version 1\n"
    "0\ttiny.map\t4\t3\t0\t1\t2\t1\t2\n"  # agent 1: (x 0, y 1) -> (2, 1)
    "0\ttiny.map\t4\t3\t3\t0\t1\t0\t2\n"  # agent 2: (3, 0) -> (1, 0)
    "0\ttiny.map\t4\t3\t1\t2\t3\t2\t2\n"  # agent 3: (1, 2) -> (3, 2)
)
TINY_EECBS = "Agent 0: (1,0)->(1,1)->(1,2)->\nAgent 1: (0,3)->(0,2)->(0,1)->\nAgent 2: (2,1)->(2,2)->(2,3)->\n"


@pytest.fixture
def tiny(write):
    write("tiny.map.scen", TINY_SCEN)
    return load_instance(write("tiny.map", TINY_MAP), agents=3, horizon=10)


def test_a_tiny_eecbs_file_reads_and_writes_back(tiny):
    plan = plan_from_eecbs(TINY_EECBS, tiny)
    assert [p.path for p in plan] == [(5, 6, 7), (4, 3, 2), (10, 11, 12)]
    assert check_plan(tiny, plan) == []
    assert plan_to_eecbs(plan, tiny) == TINY_EECBS


@pytest.mark.parametrize(
    "number,line,message,column",
    [
        (1, "Agent 1: (1,0)->(1,1)->(1,2)->", "Agent 1 where Agent 0 was expected", 7),
        (1, "Agent 0: (1,0)->(1,1)->(3,1)->", "(row 3, column 1) is off the 4 x 3 map (rows 0..2, columns 0..3)", 24),
        (
            1,
            "Agent 0: (0,1)->(1,1)->(1,2)->",
            "agent 1 starts at (0,1), but the instance says (1,0) (the cells are (row,column), not (x,y))",
            10,
        ),
        (2, "Agent 1: (0,3)->(0,1)->", "agent 2 jumps from (0,3) to (0,1)", 17),
        (3, "Agent 2: (2,1)->(2,0)->", "agent 3 jumps from (2,1) to (2,0)", 17),  # water (0,2) joins no land
        (1, "Agent 0: (1,0)->(1,1)(1,2)->", "expected '->' between cells", 22),
        (1, "Agent 0: (1,0)->[1,1]->", "expected a cell (row,column)", 17),
        (1, "Agent 0: ", "agent 1 has an empty path", 9),
        (2, "Agent one: (0,3)->", "expected a path line", 1),
    ],
)
def test_eecbs_refusals_name_line_and_column(tiny, number, line, message, column):
    lines = TINY_EECBS.splitlines()
    lines[number - 1] = line
    with pytest.raises(InputError) as err:
        plan_from_eecbs("\n".join(lines) + "\n", tiny, "paths.txt")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("paths.txt", number, column)


def test_eecbs_needs_every_agent_and_no_more(tiny):
    with pytest.raises(
        InputError, match=r"paths for 2 agents, the instance has 3 \(a Moving AI instance takes --agents 2\)"
    ):
        plan_from_eecbs("\n".join(TINY_EECBS.splitlines()[:2]) + "\n", tiny, "paths.txt")
    with pytest.raises(InputError, match="paths for 4 agents, the instance has 3") as err:
        plan_from_eecbs(TINY_EECBS + "Agent 3: (0,0)->\n", tiny, "paths.txt")
    assert (err.value.line, err.value.column) == (4, 1)
    with pytest.raises(InputError, match="with the grid instance it was planned for"):
        plan_from_eecbs(TINY_EECBS, None)


def test_a_planted_collision_in_an_eecbs_file_is_what_check_finds(tiny, write):
    # agent 3 goes up into (row 1, column 2) at step 2, where agent 1 arrives
    planted = TINY_EECBS.replace("Agent 2: (2,1)->(2,2)->(2,3)->", "Agent 2: (2,1)->(2,2)->(1,2)->(2,2)->(2,3)->")
    plan = plan_from_eecbs(planted, tiny)
    assert [(v.constraint, v.agents, v.time, v.location) for v in check_plan(tiny, plan)] == [
        ("collision", (1, 3), 2, 7)
    ]
    write("tiny.map.scen", TINY_SCEN)
    done = run_cli("check", str(write("tiny.map", TINY_MAP)), "--agents", "3", str(write("paths.txt", planted)))
    assert done.returncode == 1 and "agents 1 and 3 collide at 7 at step 2" in done.stdout


# ---- PIBT2 and LaCAM3 result files --------------------------------------------------------------


def _body(text: str) -> tuple[dict[str, str], str]:
    head, _, steps = text.partition("solution=\n")
    fields = dict(line.split("=", 1) for line in head.splitlines())
    return fields, "solution=\n" + steps


def pibt2(text: str) -> str:
    """LaCAM's file with PIBT2's header, in the order PIBT2 writes it (pibt2 src/solver.cpp lines
    211-250, MAPF_Solver::makeLogBasicInfo and makeLogSolution; PIBT+ adds comp_time_complement,
    src/pibt_plus.cpp lines 69-79)."""
    f, body = _body(text)
    header = [
        "instance=../instances/mapf/random-32-32-10.txt",
        f"agents={f['agents']}",
        f"map_file={f['map_file']}",
        "solver=PIBT_PLUS",
        "solved=1",
        f"soc={f['soc']}",
        f"lb_soc={f['soc_lb']}",
        f"makespan={f['makespan']}",
        f"lb_makespan={f['makespan_lb']}",
        "comp_time=3",
        "preprocessing_comp_time=1",
        "comp_time_complement=0",
        f"starts={f['starts']}",
        f"goals={f['goals']}",
    ]
    return "\n".join(header) + "\n" + body


def lacam3(text: str) -> str:
    """LaCAM's file with LaCAM3's header (lacam3 src/post_processing.cpp lines 97-122, with the
    lines of Planner::MSG from src/planner.cpp lines 363-370)."""
    f, body = _body(text)
    header = [f"{k}={f[k]}" for k in ("agents", "map_file", "solver", "solved", "soc", "soc_lb", "makespan")]
    header += [f"makespan_lb={f['makespan_lb']}", "sum_of_loss=237", "sum_of_loss_lb=232", "comp_time=12", "seed=0"]
    header += [
        "checkpoints=-1,",
        "comp_time_initial_solution=0",
        "cost_initial_solution=238",
        "search_iteration=53",
        "num_high_level_node=54",
        "num_low_level_node=1040",
    ]
    header += [f"starts={f['starts']}", f"goals={f['goals']}"]
    return "\n".join(header) + "\n" + body


@pytest.mark.parametrize("rewrite", [pibt2, lacam3], ids=["pibt2", "lacam3"])
def test_pibt2_and_lacam3_headers_are_read_and_what_does_not_fit_is_still_refused(random10, rewrite, write):
    text = rewrite(LACAM10.read_text())
    assert planner_format(text) == "lacam"
    plan = load_plan(write("result.txt", text), random10)
    assert plan == plan_from_lacam(LACAM10.read_text(), random10) and check_plan(random10, plan) == []
    number = next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith("starts="))
    wrong = text.replace("starts=(11,6),", "starts=(12,6),")
    with pytest.raises(InputError, match=r"agent 1 starts at \(12,6\)") as err:
        plan_from_lacam(wrong, random10, "result.txt")
    assert (err.value.line, err.value.column) == (number, 8)
    with pytest.raises(InputError, match="the plan is for 10 agents, the instance has 9"):
        plan_from_lacam(text, movingai("random-32-32-10", 9, 60))
    cut = "\n".join(text.splitlines()[:-3]) + "\n"  # cut short at a line's end
    with pytest.raises(InputError, match="makespan=53, but the last time step is 50: is the file cut short"):
        plan_from_lacam(cut, random10)


# ---- MAPF Tracker ---------------------------------------------------------------------------------


def test_tracker_strings_from_a_real_eecbs_plan_are_that_plan(random10):
    """The strings are written from EECBS's file by this test's own encoder (the tracker's
    document: d is a growing row), and the committed files hold exactly them."""
    strings = tracker_from_eecbs(EECBS10.read_text())
    assert TRACKER10.with_suffix(".txt").read_text() == "\n".join(strings) + "\n"
    eecbs = plan_from_eecbs(EECBS10.read_text(), random10)
    assert plan_from_tracker("\n".join(strings), random10) == eecbs
    assert plan_to_tracker(eecbs, random10) == "\n".join(strings) + "\n"
    assert sum(len(p.path) - 1 for p in eecbs) == 232  # the tracker's cost: the strings' decoded lengths


@pytest.mark.parametrize("suffix", [".txt", ".json", ".csv", ".yaml"])
def test_every_tracker_file_form_gives_the_same_plan(random10, suffix):
    """Bare strings; a JSON submission (one string, a line per agent); a CSV submission with
    flip_up_down TRUE and its strings flipped, as the tracker's own download writes them; a YAML
    file of two submissions (5 and 10 agents: the instance's count chooses)."""
    path = TRACKER10.with_suffix(suffix)
    assert looks_like_tracker(path.read_text())
    assert load_plan(path, random10) == plan_from_eecbs(EECBS10.read_text(), random10)


def test_flip_up_down_swaps_u_and_d(random10, write):
    strings = tracker_from_eecbs(EECBS10.read_text())
    flipped = "\n".join(s.translate(str.maketrans("ud", "du")) for s in strings) + "\n"
    expected = plan_from_eecbs(EECBS10.read_text(), random10)
    assert load_plan(write("flipped.txt", flipped), random10, flip_up_down=True) == expected
    with pytest.raises(InputError, match="leaves the 32 x 32 map"):
        load_plan(write("flipped.txt", flipped), random10)
    submission = {"map_name": "random-32-32-10", "scen_type": "random", "type_id": 1, "agents": 10}
    path = write("flipped.json", json.dumps({**submission, "flip_up_down": True, "solution_plan": flipped.split()}))
    assert load_plan(path, random10) == expected  # the submission says so itself
    base = [
        "random-32-32-10.map",
        "--scen",
        str(REAL / "random-32-32-10-random-1.scen"),
        "--agents",
        "10",
        "--horizon",
        "60",
    ]
    done = run_cli("check", str(REAL / base[0]), *base[1:], "--flip-up-down", str(write("f.txt", flipped)))
    assert done.returncode == 0 and "the plan is valid" in done.stdout, done.stderr


def test_a_submission_names_its_map_and_scenario(random10):
    json_file = TRACKER10.with_suffix(".json")
    for instance in (REAL, REAL / "random-32-32-10.map"):  # the folder, or the map alone
        done = run_cli("check", str(instance), str(json_file), "--horizon", "60")
        assert done.returncode == 0 and "the plan is valid" in done.stdout, done.stderr
    done = run_cli("check", str(REAL / "warehouse-10-20-10-2-1.map"), str(json_file))
    assert done.returncode == 2 and "the submission is for random-32-32-10.map, not warehouse" in done.stderr
    done = run_cli("check", str(DATA), str(json_file))
    assert done.returncode == 2 and "names random-32-32-10.map" in done.stderr and "not in" in done.stderr


@pytest.mark.parametrize("name, words", [("../../x", "must name files"), ("x" * 300, "which is not in")])
def test_a_submissions_map_name_stays_in_its_folder(write, name, words):
    """A map_name of 300 characters was a traceback (File name too long), and ../../x reached
    outside the folder."""
    submission = {"map_name": name, "scen_type": "random", "type_id": 1, "solution_plan": ["r"]}
    done = run_cli("check", str(REAL), str(write("sub.json", json.dumps(submission))))
    assert done.returncode == 2 and words in done.stderr and "Traceback" not in done.stderr, done.stderr


TINY_STRINGS = "rr\nll\nrr\n"  # the plan of TINY_EECBS


@pytest.mark.parametrize(
    "text,message,line,column",
    [
        ("rr\nlx\nrr\n", "'x' is not a move", 2, 2),
        ("rr\nl0w\nrr\n", "a run of 0 moves", 2, 2),
        ("rr\nlll5l\nrr\n", "agent 2 leaves the 4 x 3 map at step 4: (-1,0)", 2, 4),
        ("rr\nll\nll\n", "agent 3 cannot move 'l' from (1,2) to (0,2)", 3, 1),  # onto water
        ("rr\nll\nrr5\n", "'5' is not a move", 3, 3),
    ],
)
def test_tracker_refusals_name_line_and_column(tiny, text, message, line, column):
    assert plan_from_tracker(TINY_STRINGS, tiny) == plan_from_eecbs(TINY_EECBS, tiny)
    with pytest.raises(InputError) as err:
        plan_from_tracker(text, tiny, "solution.txt")
    assert message in err.value.message
    assert (err.value.file, err.value.line, err.value.column) == ("solution.txt", line, column)


def test_a_submission_is_checked_as_the_tracker_checks_it(tiny, write):
    fields = {"map_name": "tiny", "scen_type": "even", "type_id": 1}
    with pytest.raises(InputError, match="agents says 2, solution_plan has 3 paths"):
        plan_from_tracker(json.dumps({**fields, "agents": 2, "solution_plan": TINY_STRINGS}), tiny)
    with pytest.raises(InputError, match="paths for 2 agents, the instance has 3"):
        plan_from_tracker("rr\nll\n", tiny)
    with pytest.raises(InputError, match="solution_cost says 7, the paths' lengths sum to 6"):
        plan_from_tracker(json.dumps({**fields, "solution_cost": 7, "solution_plan": TINY_STRINGS.split()}), tiny)
    text = '{\n  "map_name": "tiny",\n  "solution_plan": ["rr", "lx", "rr"]\n}\n'
    with pytest.raises(InputError, match="'x' is not a move") as err:
        plan_from_tracker(text, tiny, "s.json")
    assert (err.value.line, err.value.column) == (3, 29)  # in the JSON text itself
    with pytest.raises(InputError, match="invalid JSON"):
        plan_from_tracker('{"solution_plan": ["rr",]}', tiny)
    with pytest.raises(InputError, match="invalid YAML") as err:
        plan_from_tracker("map_name: tiny\nsolution_plan: [rr, ll\n", tiny)
    assert err.value.line is not None


def test_tracker_strings_count_their_waits(tiny):
    """The tracker's cost is the string's length, waits and all: a plan ending in waits keeps them."""
    plan = plan_from_tracker("rrw\nll\n2wrr\n", tiny)
    assert [p.length for p in plan] == [3, 2, 4] and plan.cost.sum_of_costs == 9
    assert plan_to_tracker(plan, tiny) == "2rw\n2l\n2w2r\n"  # runs of two and more: <n><move>


def test_a_planted_collision_in_tracker_strings_is_what_check_finds(tiny):
    plan = plan_from_tracker("rr\nll\nudrr\n", tiny)  # agent 3 steps up onto agent 1's (1,1) at 1, and back
    assert [(v.constraint, v.agents, v.time, v.location) for v in check_plan(tiny, plan)] == [
        ("collision", (1, 3), 1, 6)
    ]


def test_bare_strings_are_not_mistaken_for_other_plans():
    assert looks_like_tracker(TINY_STRINGS) and looks_like_tracker("5w\n\nr\n")
    for other in ("Time A1 A2\n0 1 2\n", LACAM10.read_text(), EECBS10.read_text(), '{"plan": {"1": [1]}}'):
        assert not looks_like_tracker(other)


def test_data_readme_says_where_every_planner_file_comes_from():
    readme = (DATA / "README.md").read_text()
    for path in sorted(PLANNERS.iterdir()):
        assert path.name in readme, f"tests/data/README.md does not describe {path.name}"
    assert all(Path(p).suffix for p in PLANNERS.iterdir())

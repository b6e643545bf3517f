"""The benchmark database as Planner Arena reads it: the Python Planner Arena's own loader
(``plannerarena.database.load_database``) and the filter its Performance and Progress tabs
apply with their default selections (``plannerarena.widgets.problem_parameter_filter``)
keep every run; every run attribute and every progress attribute has values to plot; the
plots build. Property names that would collide are refused by the log writer and by the
database writer."""

from __future__ import annotations

import sqlite3

import matplotlib
import pytest

matplotlib.use("Agg")

import plotnine as p9  # noqa: E402
import polars as pl  # noqa: E402
from plannerarena.database import load_database  # noqa: E402
from plannerarena.performance import boxplot, enums_plot  # noqa: E402
from plannerarena.widgets import PROBLEM_PARAMETERS_AGGREGATE_TEXT, problem_parameter_filter  # noqa: E402

from planner.bench import BenchRequest, LocalExecutor, run_benchmark  # noqa: E402
from planner.bench.database import build_database  # noqa: E402
from planner.bench.ompl_log import Experiment, log_text, property_collisions  # noqa: E402


def default_parameters(experiments: pl.DataFrame, parameters: list[str]) -> dict[str, str]:
    """What the problem-parameter widgets select first (``problem_parameter_widget``): the
    only value, or "all (aggregate)" when there are several."""
    out = {}
    for p in parameters:
        values = experiments[p].unique().drop_nulls().to_list()
        if len(values) == 1:
            out[p] = str(values[0])
        elif len(values) > 1:
            out[p] = PROBLEM_PARAMETERS_AGGREGATE_TEXT
    return out


def arena_problems(db, not_applicable=()) -> list[str]:
    """Everything Planner Arena would not show of ``db`` (empty: all shown); attributes in
    ``not_applicable`` may be empty (NULL) in every run."""
    data = load_database(str(db))
    runs, exps, problems = data["runs"], data["experiments"], []
    con = sqlite3.connect(str(db))
    n_runs = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    con.close()
    if runs.height != n_runs:
        problems.append(f"loader joined {runs.height} of {n_runs} runs")
    for name in data["problem_names"]:
        exp = exps.filter(pl.col("experiment") == name)
        version = exp["version"].cast(pl.String).to_list()[-1]
        shown = runs.filter((pl.col("experiment") == name) & (pl.col("version").cast(pl.String) == version))
        kept = problem_parameter_filter(shown, default_parameters(exp, data["parameters"]))
        total = runs.filter(pl.col("experiment") == name).height
        if kept.height != total or total == 0:
            problems.append(f"{name}: the default filters keep {kept.height} of {total} runs")
    for attr in data["attributes"]:
        enum = data["enums"].filter(pl.col("name") == attr)
        if len(enum):
            if enums_plot(runs, enum, "").data.height == 0:
                problems.append(f"enum {attr}: no rows")
        elif runs[attr].drop_nulls().len() == 0 and attr not in not_applicable:
            problems.append(f"attribute {attr}: no values")
    prog = data["progress"]
    if prog.is_empty():
        problems.append("progress table empty")
    else:
        joined = prog.join(runs.select(["id", "planner"]), left_on="runid", right_on="id")
        for attr in prog.columns[2:]:
            if joined[attr].drop_nulls().len() == 0:
                problems.append(f"progress attribute {attr}: no values")
    return problems


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """docs/bench.md's small benchmark: mopick_test, RRTConnect and the anytime RRTstar."""
    out = tmp_path_factory.mktemp("arena") / "small"
    req = BenchRequest(["mopick_test"], ["RRTConnect", "RRTstar"], runs=2, times=[0.3], seed=1)
    res = run_benchmark(req, out, LocalExecutor(1), progress=False)
    return out / "benchmark.db", res


def test_planner_arena_shows_every_run_and_every_attribute(small):
    db, res = small
    # a point3 platform has no angles: its rotation is not measured (NULL)
    assert arena_problems(db, not_applicable={"platform rotation"}) == []
    data = load_database(str(db))
    assert data["runs"].height == 4
    assert {"scenario_margin_min", "required margin"} & set(data["parameters"]) == {"required margin"}
    for col in ("graph states", "graph motions", "simplification time", "simplified solution length", "memory",
                "approximate solution", "correct solution", "best cost"):
        assert col in data["attributes"], col
    # the values are the records'
    by_seed = {(r["planner"], r["seed"]): r for r in res.records}
    for row in data["runs"].iter_rows(named=True):
        rec = by_seed[(str(row["planner"]), row["seed"])]
        assert row["graph states"] == rec["graph_states"] and row["graph states"] >= 2
        assert row["approximate solution"] == int(rec["approximate_solution"])
        assert not (rec["approximate_solution"] and rec["planner_solved"])  # approximate only when no exact path
        if rec["planner_solved"]:
            assert row["simplified solution length"] == pytest.approx(rec["platform_length"], rel=1e-12)
            assert row["solution length"] == pytest.approx(rec["raw_platform_length"], rel=1e-12)
            assert row["best cost"] == pytest.approx(rec["best_cost"], rel=1e-12)
        else:
            assert row["solution length"] is None and row["best cost"] is None
    assert sum(r["planner_solved"] for r in res.records) >= 2
    # progress: RRTstar's runs only, best cost non-increasing within each segment
    prog = data["progress"].join(data["runs"].select(["id", "planner"]), left_on="runid", right_on="id")
    assert set(prog["planner"].cast(pl.String).unique()) == {"RRTstar"}
    for (runid, seg), grp in prog.group_by(["runid", "segment"]):
        costs = grp.sort("time")["best cost"].to_list()
        assert all(b <= a + 1e-9 for a, b in zip(costs, costs[1:])), (runid, seg)
    # the two plots build
    boxplot(data["runs"], "time", "", "o", False).draw()
    (p9.ggplot(prog.to_pandas(), p9.aes(x="time", y="best cost", color="planner")) + p9.geom_point()).draw()


def test_colliding_property_names_are_refused(tmp_path):
    assert property_collisions({"margin_min": ("REAL", 1.0), "required_margin": ("REAL", 1.0)}) == ["margin_min"]
    assert property_collisions({"margin min states": ("REAL", 1.0)}) == ["margin min states"]
    exp = Experiment(name="x", host="h", planners={"RRTConnect": [{"seed": 1, "failure": "none"}]},
                     properties={"margin_min": ("REAL", 1.0)})
    with pytest.raises(ValueError, match="margin_min"):
        log_text(exp)
    # a log made elsewhere (not by log_text) with the collision: the database is refused
    exp.properties = {"margin_mean_x": ("REAL", 1.0)}
    text = log_text(exp).replace("margin_mean_x REAL", "margin_mean REAL")
    (tmp_path / "x.log").write_text(text)
    (tmp_path / "x.db").write_text("the old database")
    with pytest.raises(RuntimeError, match="margin_mean"):
        build_database([tmp_path / "x.log"], tmp_path / "x.db")
    assert (tmp_path / "x.db").read_text() == "the old database"  # left as it was

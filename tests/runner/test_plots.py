"""Figures a paper can use (harness.runner.plots): every kind, drawn from the committed
reference folders that have it, has no two overlapping texts, one legend naming every series,
the same colour for an agent in every figure of a folder, and every factor of the suite."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from matplotlib.container import BarContainer, ErrorbarContainer  # noqa: E402

from harness.runner.leaderboard import board_from_results, build_summary, folder_suite, read_results  # noqa: E402
from harness.runner.plots import FACTORS, agent_colours, make_figures, write_figures  # noqa: E402

REFERENCE = Path(__file__).resolve().parents[2] / "results" / "reference"
#: folders that between them have every figure kind and every kind of facet
FOLDERS = ["halifax-traffic-small", "paper-planners-small", "paper-dmax-small",
           "generalization-world-small", "defaults-grid"]


@pytest.fixture(scope="module", params=FOLDERS)
def drawn(request):
    folder = REFERENCE / request.param
    results = read_results(folder)
    board = board_from_results(results, folder_suite(folder))
    figures = make_figures(board, build_summary(board, reps=200), results, plt)
    yield request.param, board, figures
    for fig in figures.values():
        plt.close(fig)


def _texts(fig):
    """Every text drawn: titles, labels, legend entries, and the tick labels of ticks inside
    their axis' view (matplotlib keeps labels of ticks outside it, undrawn)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ticks, drawn_ticks = set(), []
    for ax in fig.axes:
        for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            lo, hi = min(lo, hi), max(lo, hi)
            for tick in [*axis.get_major_ticks(), *axis.get_minor_ticks()]:
                ticks.update({id(tick.label1), id(tick.label2)})
                if lo - 1e-9 <= tick.get_loc() <= hi + 1e-9:
                    drawn_ticks += [tick.label1, tick.label2]
    out = []
    for t in [*[t for t in fig.findobj(matplotlib.text.Text) if id(t) not in ticks], *drawn_ticks]:
        if t.get_visible() and t.get_text().strip() and (t.axes is None or t.axes.get_visible()):
            out.append((t.get_text(), t.get_window_extent(renderer)))
    return out


def test_no_two_texts_overlap(drawn):
    name, _, figures = drawn
    for kind, fig in figures.items():
        boxes = _texts(fig)
        clashes = [(a, b) for (a, ba), (b, bb) in combinations(boxes, 2)
                   if ba.overlaps(bb) and ba.intersection(ba, bb).width > 1
                   and ba.intersection(ba, bb).height > 1]
        assert not clashes, f"{name}/{kind}: overlapping texts {clashes[:3]}"


def test_one_legend_names_every_series(drawn):
    name, _, figures = drawn
    for kind, fig in figures.items():
        assert len(fig.legends) == 1, f"{name}/{kind}: {len(fig.legends)} figure legends"
        named = {t.get_text() for t in fig.legends[0].get_texts()}
        for ax in fig.axes:
            assert ax.get_legend() is None, f"{name}/{kind}: a legend inside a panel"
            caps = {id(line) for c in ax.containers if isinstance(c, ErrorbarContainer)
                    for line in [c.lines[0], *c.lines[1]] if line is not None}
            for line in ax.lines:
                label = line.get_label()
                assert label in named or id(line) in caps, f"{name}/{kind}: line {label!r} not in the legend"
            bar_errors = {id(c.errorbar) for c in ax.containers if isinstance(c, BarContainer)}
            for c in ax.containers:
                if isinstance(c, BarContainer | ErrorbarContainer) and id(c) not in bar_errors:
                    assert c.get_label() in named, f"{name}/{kind}: series {c.get_label()!r} not in the legend"


def test_an_agent_has_one_colour_in_every_figure(drawn):
    name, board, figures = drawn
    keys = set(board["label"].astype(str) + board["augmentation"].map(lambda a: "" if a == "none" else f"+{a}"))
    colours = agent_colours(keys)
    for kind, fig in figures.items():
        for ax in fig.axes:
            for line in ax.lines:
                if line.get_label() in colours:
                    assert matplotlib.colors.same_color(line.get_color(), colours[line.get_label()]), (name, kind)
            for c in ax.containers:
                if isinstance(c, BarContainer) and c.get_label() in colours:
                    assert matplotlib.colors.same_color(c.patches[0].get_facecolor(), colours[c.get_label()])


def test_every_factor_the_suite_varies_is_in_every_figure(drawn):
    """No factor averaged away: each value of each varying factor appears in a panel title, on
    a tick or in the legend of every figure."""
    name, board, figures = drawn
    b = board.assign(pair=board["planner"] + "+" + board["simplifier"])
    for factor in [f for f in FACTORS if f in b and b[f].astype(str).nunique() > 1]:
        for kind, fig in figures.items():
            shown = " ".join(t for t, _ in _texts(fig)).replace("\n", "+")
            for value in b[factor].astype(str).unique():
                assert value in shown or value.replace("+", " ") in shown, (
                    f"{name}/{kind}: {factor} {value} is not shown")


def test_formats(tmp_path):
    from harness.errors import ConfigError

    for fmt in ("svg", "pdf"):
        paths = write_figures(REFERENCE / "defaults-grid", fig_dir=tmp_path / fmt, fmt=fmt)
        assert paths and all(p.suffix == f".{fmt}" and p.stat().st_size > 1000 for p in paths)
    with pytest.raises(ConfigError, match="unknown figure format"):
        write_figures(REFERENCE / "defaults-grid", fig_dir=tmp_path / "x", fmt="gif")


@pytest.mark.parametrize("unset", ["", "nan", "None"])
def test_a_factor_a_cell_does_not_set_reads_default(unset):
    # greedy and random set no velocity in paper-generalization-small: their row once read
    # "velocity" with nothing after it
    from harness.runner.plots import _condition

    assert _condition({"velocity": unset, "d_max": "0.02"}, ["velocity", "d_max"]) == (
        "velocity default, d_max 0.02")

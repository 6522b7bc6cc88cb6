"""lookahead.experiment and lookahead.report: the lab from Python.

Checked: an experiment's tables equal the CSV ``lookahead experiment`` writes
for the same settings, as numpy record arrays; findings carry the numbers
they quote; settings override the profile and unknown names, keys and
values raise before anything runs, listing the valid ones; the report
written from Python has the numbers of ``lookahead report`` (timings aside),
and a bad ``out`` or an unknown name in ``only`` raises with nothing written.
"""

import csv
import json
import math
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import lookahead

if not hasattr(lookahead._lookahead, "lab_experiment"):
    pytest.skip("this build has no lab in the package", allow_module_level=True)

CLI = os.environ.get("LOOKAHEAD_CLI")
needs_cli = pytest.mark.skipif(not CLI, reason="LOOKAHEAD_CLI is not set (ctest sets it)")

# Numbers of wall time (columns, a finding's quoted numbers) by the tokens
# of their names: they differ between any two runs.
TIMING_TOKENS = {"us", "ms", "wall", "second", "seconds", "speedup", "pps", "load", "threads"}


def is_timing(name):
    tokens = set(name.split("_"))
    return bool(tokens & TIMING_TOKENS) or "time_ratio" in name


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same_number(a, b):
    return (math.isnan(a) and math.isnan(b)) or a == b


def test_experiment_names_and_specs():
    names = lookahead.experiment_names()
    assert "mpc-init" in names and "dyna-planning" in names
    assert len(names) == len(set(names)) >= 8
    spec = lookahead.experiment_spec("mpc-lqr-iter")
    assert spec["family"] == "mpc" and spec["questions"]
    assert "lqr_iter" in [s["key"] for s in spec["settings"]]


@needs_cli
@pytest.mark.parametrize("name", ["mpc-init", "dyna-planning"])
def test_an_experiment_s_tables_are_the_programs(name, tmp_path):
    subprocess.run([CLI, "experiment", name, "--profile", "tiny", "--no-plot", "--quiet", "--out",
                    str(tmp_path)], check=True)
    r = lookahead.experiment(name, profile="tiny")
    assert r["name"] == name and r["profile"] == "tiny" and r["seeds"] is None
    assert r["tables"] and r["table"] is r["tables"][""]
    for suffix, table in r["tables"].items():
        assert isinstance(table, np.recarray)
        stem = name + ("-" + suffix if suffix else "")
        header, rows = read_csv(tmp_path / f"{stem}.csv")
        assert list(table.dtype.names) == header
        assert len(table) == len(rows)
        for i, row in enumerate(rows):
            for j, column in enumerate(header):
                if column == "label":
                    assert table[column][i] == row[j]
                elif not is_timing(column):
                    assert same_number(float(table[column][i]), float(row[j])), (stem, column, i)
    assert r["findings"]
    for f in r["findings"]:
        for number in f["numbers"].values():
            assert isinstance(number, float)
        assert (f["claim"] == "") != (f["question"] == "")
        if f["verdict"]:
            assert f["claim"] and f["claim_text"]


def test_settings_override_the_profile_and_seeds_are_independent():
    one = lookahead.experiment("mpc-lqr-iter", lqr_iter=[1, 3])
    assert one["params"] == {"lqr_iter": [1.0, 3.0]}
    table = one["table"]
    assert sorted(table["lqr_iter"].tolist()) == [1.0, 3.0]
    # The same settings give the same numbers (threads included).
    again = lookahead.experiment("mpc-lqr-iter", lqr_iter=(1, 3), threads=1)
    for column in table.dtype.names:
        if column != "label" and not is_timing(column):
            np.testing.assert_array_equal(table[column], again["table"][column])
    planning = lookahead.experiment("dyna-planning", planning=np.array([0, 5]), seeds=3, seed=4)
    assert planning["seeds"] == 3 and planning["seed"] == 4
    assert planning["tables"]["n"]["n"].tolist() == [0.0, 5.0]
    assert planning["table"].dtype.names == ("episode", "success_rate_n0", "greedy_success_n0",
                                             "success_rate_n5", "greedy_success_n5")


def test_bad_names_and_settings_raise_listing_the_valid_ones():
    with pytest.raises(lookahead.Error, match=r"mpc-magic.*valid: .*mpc-init"):
        lookahead.experiment("mpc-magic")
    with pytest.raises(lookahead.Error, match=r"mpc-lqr-iter\.lqr_itr.*valid: lqr_iter"):
        lookahead.experiment("mpc-lqr-iter", lqr_itr=[1])
    with pytest.raises(lookahead.Error, match=r"mpc-horizon\.horizon = 0 is out of range"):
        lookahead.experiment("mpc-horizon", horizon=[0, 10])
    with pytest.raises(lookahead.Error, match="profile"):
        lookahead.experiment("mpc-init", profile="huge")
    with pytest.raises(lookahead.Error, match=r"seeds = 0 is out of range"):
        lookahead.experiment("mpc-init", seeds=0)
    with pytest.raises(lookahead.Error, match=r"threads = 0 is out of range"):
        lookahead.experiment("mpc-init", threads=0)
    with pytest.raises(lookahead.Error, match=r"lqr_iter has 101 values, more than 100"):
        lookahead.experiment("mpc-lqr-iter", lqr_iter=[1] * 101)
    with pytest.raises(TypeError, match="lqr_iter"):
        lookahead.experiment("mpc-lqr-iter", lqr_iter="3")
    with pytest.raises(TypeError, match="lqr_iter"):
        lookahead.experiment("mpc-lqr-iter", lqr_iter=[True])



def numbers_of(summary):
    """Every number summary.json records per experiment that is not a timing:
    table cells by column, and each finding's text, verdict and quoted
    numbers by name (a finding that quotes a wall time aside)."""
    out = {}
    for e in summary["experiments"]:
        for t in e["tables"]:
            for j, column in enumerate(t["header"]):
                if is_timing(column):
                    continue
                out[(e["name"], t["suffix"], column)] = [row[j] for row in t["rows"]]
        for k, f in enumerate(e["findings"]):
            if any(is_timing(n["name"]) for n in f["numbers"]):  # a finding on wall time
                continue
            out[(e["name"], "finding", k, "text")] = f["text"]
            out[(e["name"], "finding", k, "verdict")] = f["verdict"]
            for n in f["numbers"]:
                out[(e["name"], "finding", k, n["name"])] = n["value"]
    return out


@needs_cli
def test_the_report_has_the_programs_numbers(tmp_path):
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    # The whole tiny report (about 17 s each on two cores).
    subprocess.run([CLI, "report", "--profile", "tiny", "--quiet", "--out", str(cli_out)],
                   check=True)
    written = lookahead.report(profile="tiny", out=py_out, jobs=2)
    assert written["out"] == str(py_out.resolve())
    assert written["experiments"] == lookahead.experiment_names()
    for f in ("index.md", "index.html", "summary.json", ".lookahead-report"):
        assert (py_out / f).exists(), f
    assert not (tmp_path / ".py.cells").exists()  # the cell store is gone once installed
    want = json.loads((cli_out / "summary.json").read_text())
    got = written["summary"]
    assert got == json.loads((py_out / "summary.json").read_text())
    assert got["schema"] == want["schema"] and got["profile"] == "tiny"
    assert got["command_line"].startswith("lookahead.report(")
    a, b = numbers_of(want), numbers_of(got)
    assert a.keys() == b.keys() and len(a) > 500
    for key in a:
        x, y = a[key], b[key]
        if isinstance(x, list):
            assert len(x) == len(y), key
            assert all((v is None and w is None) or same_number(float(v), float(w))
                       for v, w in zip(x, y)), key
        else:
            assert x == y, key
    # The same data files and figures as the program's.
    cli_files = sorted(p.relative_to(cli_out) for p in cli_out.rglob("*") if p.is_file())
    py_files = sorted(p.relative_to(py_out) for p in py_out.rglob("*") if p.is_file())
    assert cli_files == py_files
    # A second report replaces the first (it is a report: its manifest says so).
    again = lookahead.report(profile="tiny", out=py_out, only="mpc-init,search")
    names = [e["name"] for e in again["summary"]["experiments"]]
    searches = [n for n in lookahead.experiment_names() if n.startswith("search-")]
    assert names == ["mpc-init"] + searches
    assert not (py_out / "data" / "dyna-planning.csv").exists()


def test_a_bad_report_raises_before_any_work_with_nothing_written(tmp_path):
    mine = tmp_path / "not_a_report"
    mine.mkdir()
    (mine / "thesis.txt").write_text("precious")
    before = sorted(tmp_path.rglob("*"))
    with pytest.raises(lookahead.Error, match="is not a lookahead report"):
        lookahead.report(profile="tiny", out=mine, only="mpc-init")
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    with pytest.raises(lookahead.Error, match="a_file"):
        lookahead.report(profile="tiny", out=a_file, only="mpc-init")
    a_file.unlink()
    out = tmp_path / "r"
    with pytest.raises(lookahead.Error, match=r"only: 'mpc-magic' is not an experiment or family"):
        lookahead.report(profile="tiny", out=out, only=["mpc-init", "mpc-magic"])
    with pytest.raises(lookahead.Error, match="only: the list is empty"):
        lookahead.report(profile="tiny", out=out, only=[])
    with pytest.raises(lookahead.Error, match="only: the list has an empty name"):
        lookahead.report(profile="tiny", out=out, only="mpc-init,")
    with pytest.raises(lookahead.Error, match=r"jobs = 0 is out of range"):
        lookahead.report(profile="tiny", out=out, jobs=0)
    with pytest.raises(lookahead.Error, match="profile"):
        lookahead.report(profile="huge", out=out)
    assert sorted(tmp_path.rglob("*")) == before  # nothing written, nothing removed
    assert (mine / "thesis.txt").read_text() == "precious"


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signals reach only the main thread")
def test_ctrl_c_stops_an_experiment_and_a_report_with_nothing_written(tmp_path):
    out = tmp_path / "report"
    calls = {
        # Each runs for a minute or more at the full profile.
        "experiment": lambda: lookahead.experiment("dyna-slippery", profile="full"),
        "report": lambda: lookahead.report(profile="full", out=out, only="dyna-slippery,mpc",
                                           jobs=2),
    }
    for name, call in calls.items():
        timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
        timer.start()
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            call()
        timer.join()
        assert time.monotonic() - start < 5.0, name
    assert not out.exists()  # no report, and no half-written one
    assert not list(tmp_path.glob(".report.tmp-*"))
    # Nothing is left tripped: the next call runs normally.
    assert lookahead.experiment("mpc-init")["findings"]

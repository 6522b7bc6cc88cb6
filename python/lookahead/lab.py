"""The lab: the experiments of ``lookahead experiment`` and the report of ``lookahead report``.

``experiment(name, profile="tiny", **settings)`` runs one experiment of the
lab (the same code as ``lookahead experiment``) and returns its tables as
numpy record arrays, its findings (with the numbers each quotes and its
verdict) and its metadata. ``report(profile="tiny", out=...)`` writes the
report of ``lookahead report`` (index.md, index.html, summary.json,
figures/, data/) in this process. Both run in C++ without the GIL.
"""

import hashlib
import json
import numbers
import os
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _lookahead


def experiment_names() -> List[str]:
    """The lab's experiments, by family (mpc, dyna, search, muzero) then name."""
    return list(_lookahead.lab_experiment_names())


def experiment_spec(name: str) -> Dict[str, Any]:
    """What the lab knows of experiment ``name`` without running it: ``family``,
    ``title``, ``questions``, ``default_threads``, ``measures_time`` and
    ``settings`` (the keys ``experiment`` accepts, each with ``description``,
    ``low``, ``high``, ``integer``, ``list``). An unknown name raises
    ``lookahead.Error`` listing the valid ones."""
    return _lookahead.lab_experiment_spec(name)


def _setting_values(name: str, key: str, value: Any) -> List[float]:
    """One setting as the list of numbers the lab takes."""
    what = f"experiment: {name}.{key}"
    if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes)):
        raise TypeError(f"{what} must be a number or a list of numbers, got {type(value).__name__}")
    if isinstance(value, numbers.Real):
        return [float(value)]
    try:
        values = (list(np.asarray(value).reshape(-1)) if isinstance(value, np.ndarray)
                  else list(value))
    except TypeError:
        raise TypeError(
            f"{what} must be a number or a list of numbers, got {type(value).__name__}") from None
    out = []
    for v in values:
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
            raise TypeError(f"{what} must hold numbers, got {type(v).__name__}")
        out.append(float(v))
    return out


def _record_array(table: Dict[str, Any]) -> np.recarray:
    """A lab table as a numpy record array: the row labels (when the table has
    them) in a str field ``label`` first, then one float64 field per column."""
    values = table["values"]
    arrays = [values[:, i] for i in range(values.shape[1])]
    names = list(table["header"])
    if table["labels"]:
        arrays.insert(0, np.array(table["labels"], dtype=str))
        names.insert(0, "label")
    if not arrays:
        return np.rec.array(np.zeros(values.shape[0], dtype=[]))
    return np.rec.fromarrays(arrays, names=names)


def experiment(name: str, profile: str = "tiny", seeds: Optional[int] = None, seed: int = 0,
               threads: Optional[int] = None, **settings: Any) -> Dict[str, Any]:
    """Runs the lab's experiment ``name`` (``experiment_names()``) and returns its results.

    profile: ``"tiny"`` (seconds), ``"quick"`` (the quick report's settings) or
        ``"full"`` (the task issues' settings).
    seeds: independent runs where the experiment averages (``None``: the
        profile's); seed: the base seed; threads: worker threads (``None``:
        the experiment's default, as in the report).
    settings: the experiment's own settings (``experiment_spec(name)
        ["settings"]``, the keys of ``lookahead experiment --set``), each a
        number or a list of numbers (a sweep). An unknown key or a value out
        of range raises ``lookahead.Error`` naming it (and listing the valid
        keys), before anything runs.

    Returns a dict: ``tables`` - a dict from each table's suffix (``""`` for
    the main table, as in ``<name>[-<suffix>].csv``) to a numpy record array
    (field ``label`` first when the table labels its rows, then one float64
    field per column; NaN where the lab writes no value); ``table`` - the main
    table; ``captions`` - suffix to caption; ``findings`` - a list of dicts
    (``text``, ``verdict``, ``claim``, ``claim_text``, ``question``,
    ``numbers`` - each number the text quotes, by name - and ``evidence``);
    and the metadata ``name``, ``family``, ``title``, ``questions``,
    ``measures_time``, ``settings`` (the spec's), ``profile``, ``seeds``,
    ``seed``, ``threads``, ``params`` (the settings given), ``wall_seconds``.
    """
    params = {key: _setting_values(name, key, value) for key, value in settings.items()}
    out = _lookahead.lab_experiment(name, profile, seeds, seed, threads, params)
    raw = out.pop("tables")
    out["tables"] = {t["suffix"]: _record_array(t) for t in raw}
    out["captions"] = {t["suffix"]: t["caption"] for t in raw}
    out["table"] = out["tables"].get("")
    return out


def _identity() -> str:
    """What identifies the numbers of this build: the package version and a
    hash of the extension module, so that cells a killed report stored are
    reused only by the same build."""
    path = _lookahead.__file__
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            digest.update(chunk)
    return f"{_lookahead.lab_version}+py-{digest.hexdigest()[:16]}"


def report(profile: str = "tiny", out: Union[str, "os.PathLike[str]"] = "results/report",
           seeds: Optional[int] = None, seed: int = 0,
           only: Union[str, Sequence[str], None] = None, jobs: int = 2, latex: bool = False,
           quiet: bool = True) -> Dict[str, Any]:
    """Writes the report of ``lookahead report`` into ``out``, in this process.

    The same report as ``lookahead report --profile PROFILE --out OUT``
    (index.md, index.html, summary.json, figures/*.png, data/*.csv; with
    ``latex`` report.tex and, with pdflatex, report.pdf), computed by the same
    library code: the numbers of summary.json are the program's.

    profile: ``"tiny"``, ``"quick"`` or ``"full"``.
    out: the report directory: absent, empty or an earlier report holding
        only its own files (a link to one is written through).
    seeds: seeds per experiment where it averages (``None``: the profile's);
        seed: the base seed; jobs: experiments run side by side (threads).
    only: experiment or family names (a list, or one comma-separated str);
        ``None``: every experiment.
    quiet: no progress lines on stderr.

    Everything is checked before any experiment runs - an unknown name in
    ``only``, a value out of range, an ``out`` that cannot be a report
    (a file, a directory of other files, an unwritable parent), gnuplot
    missing - and raises ``lookahead.Error`` with nothing written. The report
    is written into a temporary directory beside ``out`` and swapped in, so
    a failed or interrupted run leaves no half-written report.

    Returns a dict: ``out`` (the directory), ``index_md``, ``index_html``,
    ``summary_json`` (paths), ``latex_note``, ``experiments`` (the names run)
    and ``summary`` (summary.json, parsed).
    """
    if isinstance(only, str):
        names: Optional[List[str]] = only.split(",")
    elif only is None:
        names = None
    else:
        names = list(only)
        if not all(isinstance(n, str) for n in names):
            raise TypeError("report: only must be a str or a list of str")
    out_text = os.fspath(out)
    if not isinstance(out_text, str):
        raise TypeError("report: out must be a str or a path")
    command = (f"lookahead.report(profile={profile!r}, out={out_text!r}, seeds={seeds!r}, "
               f"seed={seed!r}, only={only!r}, jobs={jobs!r}, latex={latex!r})")
    written = _lookahead.lab_report(profile, out_text, seeds, seed, names, jobs, latex, quiet,
                                    command, _identity())
    with open(written["summary_json"], encoding="utf-8") as f:
        written["summary"] = json.load(f)
    return written

"""Shared helpers of the package's tests: the reference data and a CSV reader."""

import csv
import os
import pathlib

import pytest

REFERENCE_DIR = pathlib.Path(
    os.environ.get("LOOKAHEAD_REFERENCE_DIR", pathlib.Path(__file__).resolve().parents[1] / "data" / "reference")
)


def read_csv(name):
    """The rows of a reference CSV as dicts of floats (header names as keys)."""
    with open(REFERENCE_DIR / name, newline="") as f:
        return [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]


@pytest.fixture
def reference():
    return read_csv

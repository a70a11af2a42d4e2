"""Shared fixtures: the test data (copies of the independent simulator's examples, see tests/data/README.md) and the CLI."""
import json
import os
import pathlib

import pytest

DATA = pathlib.Path(os.environ.get("HDDCAL_TEST_DATA", pathlib.Path(__file__).parents[2] / "tests" / "data"))


@pytest.fixture
def data():
    return DATA


@pytest.fixture
def cli():
    path = os.environ.get("HDDCAL_CLI")
    if not path:
        pytest.skip("HDDCAL_CLI not set (run through ctest)")
    return path


def truth(name):
    return json.loads((DATA / name).read_text())

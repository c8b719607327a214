"""Shared helpers of the sweep tests: sweep files written to tmp_path."""

import textwrap

import pytest


@pytest.fixture
def write_sweep(tmp_path):
    """Write a sweep file (dedented TOML text) and return its path."""

    def write(text: str, name: str = "sweep.toml"):
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write

"""Shared fixtures."""

import pytest

import mvds


@pytest.fixture
def paper():
    """The paper's Table 2 platform."""
    return mvds.Design()

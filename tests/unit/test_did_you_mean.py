"""A misspelled key or problem kind: the error names the closest allowed name (issue 24 §7)."""
from __future__ import annotations

import pytest

from optigrip.models.errors import InputError
from optigrip.models.spec import parse_problem
from tests.conftest import TRIANGLE


def _error(data: dict) -> InputError:
    with pytest.raises(InputError) as info:
        parse_problem(data, "p.yaml")
    return info.value


def test_misspelled_top_level_key_suggests_the_key():
    err = _error({"problem": "friction-grasp", "object": {"vertices": TRIANGLE}, "contacts": 3, "frction": 0.5})
    assert err.key == "frction" and "did you mean 'friction'?" in err.message
    assert "allowed:" in err.message  # the full list stays


def test_misspelled_problem_kind_suggests_the_kind():
    err = _error({"problem": "semiclosur", "object": {"vertices": TRIANGLE}})
    assert err.key == "problem" and "did you mean 'semiclosure'?" in err.message


def test_misspelled_nested_key_suggests_the_key():
    err = _error({"problem": "semiclosure", "object": {"vertces": TRIANGLE}})
    assert err.key == "object.vertces" and "did you mean 'vertices'?" in err.message


def test_no_suggestion_for_a_key_like_nothing_allowed():
    err = _error({"problem": "semiclosure", "object": {"vertices": TRIANGLE}, "zzzzqqq": 1})
    assert "did you mean" not in err.message and err.key == "zzzzqqq"

"""initializationOptions, typed where they arrive (lsp/options.py): options that are not an object,
unknown ones and ones of the wrong type are taken as not given, as the server always did."""

from __future__ import annotations

import pytest

from mmapf_ql.lsp.options import InitializationOptions


@pytest.mark.parametrize(
    ("raw", "pictures", "token"),
    [
        (None, False, None),
        ({"pictures": True, "token": "t"}, True, "t"),
        ({"pictures": False}, False, None),
        ({"pictures": "yes"}, False, None),
        ({"pictures": 1}, False, None),
        ({"token": 42}, False, None),
        ({"token": ["t"]}, False, None),
        ({"colour": "blue", "pictures": True}, True, None),
        (["pictures"], False, None),
        ("pictures", False, None),
    ],
)
def test_an_option_of_the_wrong_type_is_taken_as_not_given(raw, pictures, token):
    assert InitializationOptions.structure(raw) == InitializationOptions(pictures=pictures, token=token)

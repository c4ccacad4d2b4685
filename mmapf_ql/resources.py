"""Locate the grammar and encodings the same way from a checkout and from an installed wheel.

A wheel carries them under ``mmapf_ql/_data/`` (force-included by hatchling); a checkout or an
editable install has them at the repository top level, next to the package.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


@cache
def data_dir(name: str) -> Path:
    for candidate in (_PACKAGE / "_data" / name, _PACKAGE.parent / name):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"mmapf-ql data folder {name!r} is missing from the installation")


def encoding(filename: str) -> Path:
    return data_dir("encodings") / filename


def grammar(filename: str) -> Path:
    return data_dir("grammar") / filename

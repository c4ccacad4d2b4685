"""The ranges every number from outside must fit before it reaches clingo or a grounding."""

from __future__ import annotations

from mmapf_ql.errors import InputError

MAX_INT = 2**31 - 1
"""clingo's numbers are 32-bit: a larger one would wrap around silently."""
MAX_HORIZON = 100_000
MAX_VERTICES = 4_000_000
"""Far beyond any Moving AI map (the largest are 1,024 × 1,024 cells); the bound keeps a typo
from grounding for hours."""
DEFAULT_BUDGET = 10.0
"""The seconds a question may take unless told otherwise: every search in it together (the
alternative, the counterfactuals, the current plan it needs), so that an answer always comes,
and says what is proven."""
MAX_TIME_LIMIT = 1e7


def seconds(text: str) -> float | None:
    """A time limit as a person writes it: a number of seconds, or ``none`` (0 too) for no limit."""
    if text.strip().lower() == "none":
        return None
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f"a time limit is a number of seconds or none, not {text!r}") from None
    if not 0 <= value <= MAX_TIME_LIMIT:  # also NaN
        raise ValueError(f"a time limit is a number of seconds from 0 (none) to {MAX_TIME_LIMIT:g}, not {text!r}")
    return value or None


def is_whole(value, low: int = 0, high: int = MAX_INT) -> bool:
    """An int (not a bool) from ``low`` to ``high``."""
    return isinstance(value, int) and not isinstance(value, bool) and low <= value <= high


def too_large(digits: str) -> str | None:
    """Why a number written as ``digits`` does not fit clingo, or None (and no 5,000-digit int()
    is ever attempted)."""
    if len(digits) > 10 or int(digits) > MAX_INT:
        return f"{digits[:12]}{'...' if len(digits) > 12 else ''} is larger than {MAX_INT:,}, clingo's largest number"
    return None


def in_range(value: int, what: str, low: int = 0, high: int = MAX_INT, file: str | None = None) -> int:
    if not is_whole(value, low, high):
        raise InputError(f"{what} must be a whole number from {low} to {high:,}, not {value!r}", file=file)
    return value

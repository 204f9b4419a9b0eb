"""Argument checks that several modules of the package share (private).

Each raises ValueError with a message that names the argument and the bad
value, e.g. ``episodes: must be an integer >= 1, got 0``.
"""
from __future__ import annotations

import numpy as np

PROGRESS_MODES = ("auto", "bar", "lines", "none")


def check_int(name, value, minimum=1, allow_none=False):
    """``value`` as an int >= ``minimum`` (None passes through with ``allow_none``);
    bools and floats are refused."""
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise ValueError(f"{name}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_confidence(confidence):
    """A confidence level in (0, 1), as a float."""
    if not (isinstance(confidence, (float, int)) and 0 < confidence < 1):
        raise ValueError(f"confidence: must be in (0, 1), got {confidence!r}")
    return float(confidence)


def check_columns(df, *names):
    """``df`` (the DataFrame of analysis.load_experiment) has the columns ``names``."""
    missing = [n for n in names if n not in df.columns]
    if missing:
        raise ValueError(f"df: missing column(s) {missing}; expected the DataFrame of "
                         f"load_experiment() (columns variant, seed, episode, ...)")


def progress_mode(progress):
    """A progress argument (True, False, None or one of PROGRESS_MODES) as a mode name."""
    if progress is True:
        return "auto"
    if progress is False or progress is None:
        return "none"
    if isinstance(progress, str) and progress in PROGRESS_MODES:
        return progress
    raise ValueError(f"progress: must be True, False or one of {', '.join(PROGRESS_MODES)}, "
                     f"got {progress!r}")

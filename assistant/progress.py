"""The one progress bar of long work (training, simulations, power, sweeps): tqdm on stderr.

On a terminal it is tqdm's bar, as before. When stderr is not a terminal (a pipe, a log file,
a CI job, a server's log) tqdm would turn itself off and a 40-second run would print nothing;
here it prints instead a plain line at most every ``TQDM_MININTERVAL`` seconds (tqdm's own
variable; default `LINE_INTERVAL_S`), starting once the work has taken that long, so a short
run stays quiet and a long one reports ``desc: 12/40 (30%) [00:15<00:35]``.
"""

from __future__ import annotations

import os
import sys
from typing import Any, TextIO

from tqdm import tqdm

LINE_INTERVAL_S = 5.0
LINE_FORMAT = "{desc}: {n:.0f}/{total_fmt} ({percentage:.0f}%) [{elapsed}<{remaining}{postfix}]"


class _Lines:
    """A file for tqdm that turns each redraw (``\\r`` + the bar) into one line of its own."""

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.encoding = getattr(stream, "encoding", None) or "utf-8"

    def write(self, text: str) -> int:
        line = text.replace("\r", "").rstrip()
        if line:
            self.stream.write(line + "\n")
            self.stream.flush()
        return len(text)

    def flush(self) -> None:
        self.stream.flush()


def line_interval() -> float:
    try:
        return max(0.0, float(os.environ.get("TQDM_MININTERVAL", LINE_INTERVAL_S)))
    except ValueError:
        return LINE_INTERVAL_S


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


def progress_bar(iterable=None, *, show: bool | None = None, **kwargs) -> tqdm:
    """``tqdm(iterable, **kwargs)`` on stderr. ``show``: False hides it; None or True show a
    bar on a terminal and lines elsewhere (see the module doc)."""
    if show is False:
        return tqdm(iterable, disable=True, **kwargs)
    stream = sys.stderr
    if _is_terminal(stream):
        return tqdm(iterable, disable=False, file=stream, **kwargs)
    interval = line_interval()
    kwargs.update(bar_format=LINE_FORMAT, leave=True, mininterval=interval, delay=interval, miniters=1)
    return tqdm(iterable, disable=False, file=_Lines(stream), dynamic_ncols=False, **kwargs)

"""Coping with a bright light (thesis 2.1.2, 2.1.3): when a window read shows the video
saturated, read again through a filter of the camera's filter wheel.

The limiter keeps the video at 1 V, so faces brighter than that read alike and merge
(a held cube's light faces with its top); SETCLIP cannot part them, because what it
would need was never digitised. The operator's remedy is less light on the vidicon: a
colour filter passes about half of it, so every face is back inside the range and
SETCLIP spreads them over the levels again.
"""

from __future__ import annotations

import dataclasses
import logging
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from planexec.hw.window import ImageSource, Window
from planexec.perception.corner.types import FeatureQuery, FindResult

log = logging.getLogger(__name__)

SATURATION_FILTER = "green"
"""The filter put in when the video saturates: the one that passes the most light of
the three colours (about half), so dim faces keep their contrast."""

Finder = Callable[[ImageSource, Window, FeatureQuery], FindResult]
Note = Callable[..., None]
"""``note(kind, **data)``: writes a record to the run's trace (SkillContext.record)."""


@contextmanager
def through_filter(source: Any, name: str) -> Iterator[None]:
    """The camera's filter wheel at ``name`` for the block, turned back to clear after it
    (also when the block fails): every look through a filter ends at clear."""
    source.set_filter(name)
    try:
        yield
    finally:
        source.set_filter("clear")


def coping_with_light(find: Finder, note: Note | None = None) -> Finder:
    """``find`` that, when its windows show the video saturated and the source has a
    filter wheel, finds again through :data:`SATURATION_FILTER` and turns back to clear.
    The filtered find's result is taken when it finds the feature (the clear one's may be
    a corner of merged faces), else the clear one's; the windows read add up. ``note``
    records each such look in the trace."""

    def run(source: ImageSource, window: Window, query: FeatureQuery) -> FindResult:
        first = find(source, window, query)
        if not first.saturated or getattr(source, "set_filter", None) is None:
            return first
        with through_filter(source, SATURATION_FILTER):
            again = find(source, window, query)
        taken = again if again.found else first
        reads = first.windows_read + again.windows_read
        log.info("saturated video at window %.0f, %.0f: found again through the %s filter "
                 "(%s clear, %s filtered)", window.x, window.y, SATURATION_FILTER,
                 first.found, again.found)
        if note is not None:
            note("measurement", what="saturated window", window=[window.x, window.y],
                 filter=SATURATION_FILTER, found_clear=first.found,
                 found_filtered=again.found, still_saturated=again.saturated,
                 windows_read=reads)
        return dataclasses.replace(taken, windows_read=reads, saturated=True,
                                   filter=SATURATION_FILTER if again.found else "clear")

    return run

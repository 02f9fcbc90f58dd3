"""SRCHIMAG (thesis 3.2.3, fig. 21): SEARCH's spiral, FOLINE and FOLMATCH, and
find_feature, the corner-finder's entry point."""

from __future__ import annotations

import logging
import math

from planexec.hw.window import ImageSource, Window
from planexec.perception.corner.findimag import Outcome, Pass, Reader, findimag, input_check
from planexec.perception.corner.positional import positional
from planexec.perception.corner.types import Feature, FeatureQuery, FindFailure, FindResult

log = logging.getLogger(__name__)

_new_result = positional(FindResult)

FOLINE_STEP = 0.5
"""FOLINE moves the window by half its size along the line (3.2.3)."""
FOLMATCH_STEP_LINE = 0.5
FOLMATCH_STEP_CORNER = 2.0 / 3.0
"""FOLMATCH moves along the contra-matched side by 1/2 (line) or 2/3 (corner) of the
window, so that a wrong corner is out of the next window (3.2.3)."""


def spiral(search: int) -> list[tuple[int, int]]:
    """Half-window offsets of the (2 SEARCH + 1)^2 spiral positions, centre first and
    then ring by ring outwards (3.2.3 SEARCH, fig. 22)."""
    out = [(0, 0)]
    for r in range(1, search + 1):
        ring = [(i, j) for i in range(-r, r + 1) for j in range(-r, r + 1)
                if max(abs(i), abs(j)) == r]
        ring.sort(key=lambda p: math.atan2(-p[1], p[0]) % (2 * math.pi))
        out.extend(ring)
    return out


class _Search:
    """The state of one SRCHIMAG call: the search space, the reader, the visits."""

    def __init__(self, reader: Reader, window: Window, query: FeatureQuery) -> None:
        self.reader = reader
        self.query = query
        self.w, self.h = window.width, window.height
        self.cx, self.cy = window.x, window.y
        self.half_x = (query.search + 1) * self.w / 2.0
        self.half_y = (query.search + 1) * self.h / 2.0
        self.frame = reader.source.frame_shape
        self.starts: set[tuple[int, int]] = set()
        self.reasons: list[str] = []

    def in_space(self, win: Window) -> bool:
        return (abs(win.x - self.cx) + self.w / 2.0 <= self.half_x + 1e-9
                and abs(win.y - self.cy) + self.h / 2.0 <= self.half_y + 1e-9
                and input_check(win, self.frame) is None)

    def look(self, win: Window) -> Pass | None:
        """FINDIMAG at a window of the search, unless it is outside or seen already."""
        if not self.in_space(win) or win.origin in self.starts:
            return None
        self.starts.add(win.origin)
        got = findimag(self.reader, win, self.query, searching=True)
        if got.failure is not None:
            self.reasons.append(got.failure.value)
        return got

    def step_from(self, f: Feature, d: tuple[float, float], frac: float) -> Window:
        size = abs(d[0]) * self.w + abs(d[1]) * self.h
        return Window(f.vertex[0] + frac * size * d[0], f.vertex[1] + frac * size * d[1],
                      self.w, self.h)

    def foline(self, line: Feature) -> Pass | None:
        """FOLINE: follow a line both ways by half windows until a corner that matches
        properly is found, nothing is found, or the search space ends (3.2.3)."""
        for sign in (1.0, -1.0):
            cur = line
            d = (sign * line.sides[0][0], sign * line.sides[0][1])
            while True:
                got = self.look(self.step_from(cur, d, FOLINE_STEP))
                if got is None or got.outcome is Outcome.FAILED:
                    break
                if got.outcome is Outcome.FOUND:
                    return got
                nxt = got.feature
                if got.outcome is not Outcome.LINE or nxt is None:
                    break
                nd = nxt.sides[0]
                d = nd if nd[0] * d[0] + nd[1] * d[1] >= 0 else (-nd[0], -nd[1])
                cur = nxt
        return None

    def folmatch(self, feat: Feature) -> Pass | None:
        """FOLMATCH: move along the contra-matched side, 1/2 window from a line or 2/3
        from a corner, while contra-matching features are found (3.2.3, fig. 23)."""
        cur = feat
        while True:
            side = cur.sides[cur.match - 1]
            frac = FOLMATCH_STEP_LINE if cur.is_line else FOLMATCH_STEP_CORNER
            got = self.look(self.step_from(cur, side, frac))
            if got is None or got.outcome is Outcome.FAILED:
                return None
            if got.outcome is Outcome.FOUND:
                return got
            if got.outcome is not Outcome.CONTRA or got.feature is None:
                return None
            cur = got.feature

    def run(self) -> Pass | None:
        """SEARCH: the spiral; a line or a contra-match hands over to FOLINE / FOLMATCH.

        Unlike the thesis, a FOLINE or FOLMATCH that ends without the feature resumes
        the spiral instead of failing the whole search (windows already analysed are
        not read again)."""
        for i, j in spiral(self.query.search):
            got = self.look(Window(self.cx + i * self.w / 2.0, self.cy + j * self.h / 2.0,
                                   self.w, self.h))
            if got is None:
                continue
            if got.outcome is Outcome.FOUND:
                return got
            follow = None
            if got.outcome is Outcome.LINE and got.feature is not None:
                follow = self.foline(got.feature)
            elif got.outcome is Outcome.CONTRA and got.feature is not None:
                follow = self.folmatch(got.feature)
            if follow is not None:
                return follow
        return None


def find_feature(source: ImageSource, window: Window,
                 query: FeatureQuery | None = None) -> FindResult:
    """Find a line or corner near ``window`` (SRCHIMAG, thesis 3.2.3).

    Never raises for a window it can explain: illegal parameters, refused window reads
    and every EYEFLG reason come back as ``FindResult.failure``.
    """
    query = query or FeatureQuery()
    reader = Reader(source)
    why = input_check(window, source.frame_shape)                       # INPUT
    if why is not None:
        return FindResult(False, failure=FindFailure.ILLEGAL_PARAMETERS, detail=why)
    if query.search <= 0:
        got = findimag(reader, window, query)
    else:
        search = _Search(reader, window, query)
        searched = search.run()
        if searched is None:
            return _result(reader, None, FindFailure.SEARCH_EXHAUSTED,
                           "reasons seen: " + ", ".join(sorted(set(search.reasons))))
        got = searched
    if got.outcome is Outcome.FOUND:
        return _result(reader, got, None, "")
    return _result(reader, None, got.failure or FindFailure.NO_BOUNDARY, got.detail)


def _result(reader: Reader, got: Pass | None, failure: FindFailure | None,
            detail: str) -> FindResult:
    traces = reader.traces
    saturated = any([t.saturated for t in traces])
    return _new_result(got is not None, tuple(got.features) if got else (), failure,
                       reader.reads, tuple([t.window for t in traces]), detail, tuple(traces),
                       saturated)

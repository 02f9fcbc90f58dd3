"""The plan library: finding plan files by name or relative path, loading (parse, then
link) and caching them, and the cycle check; :func:`load_plan` is the way in.

A plan named in a ``plan:`` step (or a recovery route) is looked up as
``<name>.yaml`` (or ``.yml``) in the calling plan's folder, then in the library
folders, then in the built-in plans (planexec/data/plans). A value with a
slash or a ``.yaml``/``.yml`` ending is a path relative to the calling file.
"""

from __future__ import annotations

import gc
import logging
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from planexec.bundled import BUILTIN_PLANS, did_you_mean, find_plan_file, plan_names
from planexec.errors import PlanError
from planexec.plan.compiled import CompiledPlan
from planexec.plan.link import MAX_NESTING, link
from planexec.plan.loader import parse_plan
from planexec.plan.params import bind
from planexec.yamlio import Marks

log = logging.getLogger(__name__)

__all__ = ["MAX_NESTING", "PlanCycle", "PlanLibrary", "is_path_ref", "load_plan"]


class PlanCycle(Exception):
    """Raised inside the library when a plan (indirectly) calls itself."""

    def __init__(self, chain: list[Path]) -> None:
        super().__init__(" -> ".join(p.name for p in chain))
        self.chain = chain


def is_path_ref(ref: str) -> bool:
    """A ``plan:`` value that is a relative path rather than a name."""
    return "/" in ref or "\\" in ref or ref.endswith((".yaml", ".yml"))


class PlanLibrary:
    """Loads plan files once each, resolving the plans they call."""

    def __init__(self, dirs: Sequence[str | Path] = (), *, registry: Any = None,
                 builtin: bool = True) -> None:
        self.dirs = [Path(d) for d in dirs]
        if builtin:
            self.dirs.append(BUILTIN_PLANS)
        if registry is None:
            from planexec.skills.base import registry as default_registry

            registry = default_registry
        self.registry = registry
        self._cache: dict[Path, CompiledPlan] = {}
        self._loading: list[Path] = []
        self._levels: list[int] = []
        """The nesting level each plan in ``_loading`` is linked at (the top plan: 0)."""

    def search_dirs(self, base: Path | None) -> list[Path]:
        """Folders searched for a plan name called from a file in ``base``."""
        return ([base] if base is not None else []) + self.dirs

    def find(self, ref: str, base: Path | None) -> Path | None:
        """The file a ``plan:`` reference names, or None."""
        if is_path_ref(ref):
            p = Path(ref)
            if not p.is_absolute() and base is not None:
                p = base / p
            return p.resolve() if p.is_file() else None
        for d in self.search_dirs(base):
            for ext in (".yaml", ".yml"):
                p = d / f"{ref}{ext}"
                if p.is_file():
                    return p.resolve()
        return None

    def names(self, base: Path | None = None) -> list[str]:
        """Plan names available from ``base`` (for messages and completion)."""
        found: set[str] = set()
        for d in self.search_dirs(base):
            if d.is_dir():
                found.update(p.stem for p in d.iterdir() if p.suffix in (".yaml", ".yml"))
        return sorted(found)

    @property
    def level(self) -> int:
        """The nesting level of the plan being linked now."""
        return self._levels[-1] if self._levels else 0

    def chain(self) -> str:
        """The plans being linked, outermost first (for nesting-limit messages)."""
        names = [p.stem for p in self._loading]
        if len(names) > 7:
            names = [*names[:3], "...", *names[-3:]]
        return " -> ".join(names)

    def load(self, path: Path, *, text: str | None = None, level: int = 0) -> CompiledPlan:
        """The compiled plan in ``path`` (cached), linked at nesting ``level``; raises
        PlanCycle for a cycle."""
        key = path.resolve() if text is None else path
        if key in self._loading:
            chain = self._loading[self._loading.index(key):] + [key]
            raise PlanCycle(chain)
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        self._loading.append(key)
        self._levels.append(level)
        try:
            parsed, marks = parse_plan(path, text=text)
            plan = link(parsed, marks, key, self)
        finally:
            self._loading.pop()
            self._levels.pop()
        self._cache[key] = plan
        log.debug("loaded plan %s from %s", plan.name, path)
        return plan

    def resolve_call(self, ref: str, base: Path | None, marks: Marks,
                     at: tuple[str | int, ...], level: int = 1) -> CompiledPlan:
        """The plan a reference names, linked at nesting ``level``, with errors located
        at the reference."""
        target = self.find(ref, base)
        if target is None:
            if is_path_ref(ref):
                raise marks.error(PlanError, f"plan file {ref!r} not found (relative to "
                                  f"{base or '.'})", at)
            names = self.names(base)
            import difflib  # here: only a missing plan needs it (start-up)

            close = difflib.get_close_matches(ref, names, n=3)
            known = ", ".join(close or names[:10]) or "none"
            known += ", ..." if not close and len(names) > 10 else ""
            where = ", ".join(str(d) for d in self.search_dirs(base))
            raise marks.error(PlanError, f"unknown plan {ref!r}; looked in {where}; "
                              f"{'similar' if close else 'plans found'}: {known}", at)
        try:
            return self.load(target, level=level)
        except PlanCycle as cyc:
            raise marks.error(PlanError, f"plan cycle: {cyc}", at) from None

    def load_top(self, path: str | Path, overrides: Mapping[str, Any], *,
                 text: str | None = None, require_params: bool = True) -> CompiledPlan:
        """The plan a user runs, with its parameter values (overrides over defaults)."""
        if text is None:
            path = find_plan_file(path)  # a bundled plan by name, as everywhere
        p = Path(path)
        if text is None and not p.is_file():
            if p.exists():
                raise PlanError("not a file", file=str(path))
            stem = p.name.removesuffix(".yaml").removesuffix(".yml")
            raise PlanError(f"plan file not found, nor a bundled plan of that name"
                            f"{did_you_mean(stem, plan_names())}", file=str(path))
        plan = self.load(p, text=text)
        from_text = all(isinstance(v, str) for v in overrides.values())
        params = plan.params
        if not require_params:
            params = {n: s for n, s in params.items() if s.default is not None or n in overrides}
            unknown = [n for n in overrides if n not in plan.params]
            if unknown:
                params = dict(plan.params)  # let bind() name the unknown one
        try:
            values = bind(params, overrides, from_text=from_text)
        except (KeyError, ValueError) as exc:
            msg = exc.args[0] if exc.args else str(exc)
            name = next((n for n in plan.params if repr(n) in msg), None)
            src = plan.source
            line = src.line if src else None
            col = src.column if src else None
            if name is not None and name in plan.param_lines:
                line, col = plan.param_lines[name]
            hint = (f" (given as -p {name}=...)" if name in overrides
                    else " (set it with -p name=value)")
            raise PlanError(f"{msg}{hint}", file=str(path), line=line, column=col) from None
        return plan.with_values(values)


def load_plan(path: str | Path, library_dirs: Sequence[str | Path] = (),
              overrides: Mapping[str, Any] | None = None, *, text: str | None = None,
              registry: Any = None, require_params: bool = True) -> CompiledPlan:
    """Load, check and compile a plan file and every plan it calls.

    ``library_dirs``: where plan names are looked up (after the plan's own folder;
    the built-in plans come last). ``overrides``: parameter values, strings as typed
    on the command line (``-p name=value``) or typed values. ``text``: the file's
    contents when they do not come from disk. ``require_params=False`` (for
    ``validate``) accepts parameters without a value; ``param_values`` then holds only
    those that have one. Raises PlanError.
    """
    library = PlanLibrary(library_dirs, registry=registry)
    with cyclic_gc_paused():
        return library.load_top(path, overrides or {}, text=text,
                                require_params=require_params)


@contextmanager
def cyclic_gc_paused() -> Iterator[None]:
    """Python's cyclic garbage collector off for a block that allocates much and frees
    little (a plan load: YAML nodes, marks, pydantic models, compiled nodes, nearly all
    kept). Each full collection walks every object alive, so with the collector on a
    load costs more per step the bigger the plan (41 -> 77 us per step from 1k to 30k
    steps); off, it is linear. Reference counting still frees what the block drops; the
    collector, back on after it, finds any cycles left."""
    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()

"""The skill base class, the context a skill runs in, and the one skill registry.

A skill is one manipulation or perception routine of the thesis (UNGRASP, LIFT,
FIND_HAND, ...: 5.1.7) with its contract made explicit: typed arguments, the
guard rules it needs (5.1.6), whether repeating it is harmless, the failure
codes it may raise, and its world-model updates split by phase so the executor
can apply them at the thesis' times: *before* the hardware command (kept even if
the command fails), *after success*, and *after failure*.

A skill class is ``Skill[ArgsModel, ResultModel]`` (``None`` for no result): its
``Args`` and ``Result`` come from those parameters, and its phases receive the
arguments already typed, so no skill checks their types itself.

Subclasses register themselves by their ``name`` class attribute; classes
without a ``name`` of their own (abstract bases) are skipped, and a name used by
two different classes is refused.
"""

from __future__ import annotations

import importlib
import importlib.util
import logging
import pkgutil
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, Generic, TypeVar, get_args, get_origin

from pydantic import BaseModel, ConfigDict

from planexec.errors import RobotFailure
from planexec.skills.run_state import RunState

if TYPE_CHECKING:
    import numpy as np

    from planexec.hw.protocols import Arm, Camera, Clock, Hand
    from planexec.world import GuardSubject, WorldModel

log = logging.getLogger(__name__)

A = TypeVar("A", bound=BaseModel)
"""A skill's arguments (a pydantic model)."""
R = TypeVar("R", bound=BaseModel | None)
"""A skill's result (a pydantic model, or None)."""


class SkillArgs(BaseModel):
    """Base of a skill's arguments: unknown keys refused, values frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoArgs(SkillArgs):
    """Arguments of a skill that takes none."""


@dataclass
class Hardware:
    """The robot's hardware as the robot side may use it (the hw protocols only).

    Any part may be ``None`` (a test double without a camera, say); a skill that
    needs a missing part fails with a clear message.
    """

    arm: Arm | None = None
    hand: Hand | None = None
    camera: Camera | None = None
    clock: Clock | None = None
    hold: Callable[[float], None] | None = None
    """Let time pass with everything holding still (the simulator's ``step``)."""

    def wait(self, seconds: float) -> None:
        """Let simulated time pass (retry backoff): through ``hold`` when given, else by
        advancing a clock that can (the test doubles' SimClock)."""
        if seconds <= 0:
            return
        if self.hold is not None:
            self.hold(seconds)
            return
        advance = getattr(self.clock, "advance", None)
        if advance is not None:
            advance(seconds)

    @property
    def now(self) -> float:
        """Simulated seconds, 0 without a clock (traces never hold wall time)."""
        return self.clock.now if self.clock is not None else 0.0


def _no_record(kind: str, **data: Any) -> None:
    return None


@dataclass
class SkillContext:
    """What a skill may use while it runs: hardware, randomness, the trace.

    One context serves a whole run; the executor updates ``stack``, ``step`` and
    ``attempt`` before each call, so skills must not keep it between calls.
    """

    hardware: Hardware = field(default_factory=Hardware)
    seed: int = 0
    """Seeds :attr:`rng`."""
    world: WorldModel | None = None
    """The world model, for reading in ``command`` (updates belong to the phases)."""
    stack: tuple[str, ...] = ()
    step: str = ""
    attempt: int = 1
    recorder: Callable[..., None] = _no_record
    believed: Any = None
    """The robot's believed models (camera parameters, hand geometry: never truth)."""
    run: RunState = field(default_factory=RunState)
    """What the run's skills learned and share (the camera model calibration updating
    left, the height shift, the services): typed fields, traced when they change."""

    _rng: np.random.Generator | None = field(default=None, init=False, repr=False)

    @property
    def rng(self) -> np.random.Generator:
        """The run's numpy Generator (seeded by ``seed``), made on first draw: a run whose
        skills never draw imports no numpy."""
        if self._rng is None:
            import numpy as np

            self._rng = np.random.default_rng(self.seed)
        return self._rng

    @property
    def arm(self) -> Arm:
        return self._need("arm")

    @property
    def hand(self) -> Hand:
        return self._need("hand")

    @property
    def camera(self) -> Camera:
        return self._need("camera")

    def need_world(self) -> WorldModel:
        """The world model, or SkillError naming the step that needs it."""
        if self.world is None:
            from planexec.errors import SkillError

            raise SkillError(f"the skill at {self.step!r} needs the world model")
        return self.world

    def _need(self, part: str) -> Any:
        value = getattr(self.hardware, part)
        if value is None:
            from planexec.errors import SkillError

            raise SkillError(f"this run has no {part}; the skill at {self.step!r} needs one")
        return value

    def record(self, kind: str, **data: Any) -> None:
        """Write a JSON-able record (a hardware command, a measurement) to the trace."""
        self.recorder(kind, **data)


def _parameters(cls: type) -> tuple[Any, Any] | None:
    """The (Args, Result) a class gives ``Skill[...]`` among its bases, if it does."""
    for base in getattr(cls, "__orig_bases__", ()):
        if get_origin(base) is Skill:
            args, result = get_args(base)
            return args, (None if result is type(None) else result)
    return None


class Skill(Generic[A, R]):
    """Base of every skill: ``class NAME(Skill[NameArgs, NameResult])`` sets ``name``
    and overrides phases (``Args`` and ``Result`` follow from the parameters; a plain
    ``Skill`` subclass may set them itself).

    The executor calls, per step: the guard rules (``guards`` plus the step's),
    ``before`` inside one world transaction, ``command``, then ``after_success``
    or ``after_failure`` each inside its own transaction (thesis 5.1.7: the
    before-updates stay even if the command fails).
    """

    name: ClassVar[str]
    Args: ClassVar[type[BaseModel]] = NoArgs
    Result: ClassVar[type[BaseModel] | None] = None
    guards: ClassVar[tuple[str, ...]] = ()
    idempotent: ClassVar[bool] = True
    resumes_after: ClassVar[tuple[type[RobotFailure], ...]] = ()
    """Failures (exactly these classes, not their subclasses) after which a skill that is
    not idempotent may still be retried: the retry resumes it, moving from where the arm
    stopped to the target the skill computed when it began (LIFT after an arm stop,
    5.1.6), instead of repeating the move."""
    failure_codes: ClassVar[tuple[type[RobotFailure], ...]] = ()
    testing: ClassVar[bool] = False
    """A test double (planexec.skills.testing), hidden from ``planexec skills`` by default."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        params = _parameters(cls)
        if params is not None:
            for attr, given in zip(("Args", "Result"), params, strict=True):
                if isinstance(given, TypeVar):
                    continue
                if attr in cls.__dict__ and cls.__dict__[attr] is not given:
                    raise TypeError(f"{cls.__qualname__}.{attr} is not the {given!r} of "
                                    "its Skill[...] parameters")
                setattr(cls, attr, given)
        if "name" in cls.__dict__:
            registry.register(cls)

    @classmethod
    def resumes(cls, code: str) -> bool:
        """Whether a retry after a failure with this code resumes the skill (see
        ``resumes_after``): repeating it is then safe though it is not idempotent."""
        return cls.idempotent or any(f.code == code for f in cls.resumes_after)

    # -- the phases (defaults do nothing) -------------------------------------------

    def guard_subject(self, args: A, ctx: SkillContext) -> GuardSubject:
        """What the guard rules look at: by default the ``object``/``target`` args."""
        from planexec.world import GuardSubject

        fields = type(args).model_fields  # a missing name would take pydantic's slow miss path
        obj, target, position = (getattr(args, n) if n in fields else None
                                 for n in ("object", "target", "position"))
        return GuardSubject(object=obj, target=target, position=position)

    def before(self, args: A, world: WorldModel, ctx: SkillContext) -> None:
        """World-model updates made before the hardware command (kept on failure)."""

    def command(self, args: A, ctx: SkillContext) -> R | None:
        """The hardware command; returns a ``Result`` or raises a RobotFailure (the
        executor checks that a skill with a ``Result`` returned one)."""
        return None

    def after_success(self, args: A, result: R, world: WorldModel, ctx: SkillContext) -> None:
        """World-model updates once the command succeeded (``result``: the command's)."""

    def after_failure(self, args: A, failure: RobotFailure,
                      world: WorldModel, ctx: SkillContext) -> None:
        """World-model updates once the command failed (before the handler decides)."""

    def halt(self, ctx: SkillContext) -> None:
        """Safe stop of whatever this skill set in motion: by default halt the arm."""
        arm = ctx.hardware.arm
        if arm is not None:
            arm.halt()


class Registry:
    """Skill classes by name; filled by ``Skill.__init_subclass__``.

    The skill modules of the ``planexec.skills`` package are imported on the
    first lookup, so ``registry.get("UNGRASP")`` works without importing them.
    """

    def __init__(self, package: str = "planexec.skills") -> None:
        self._skills: dict[str, type[Skill]] = {}
        self._package = package
        self._loaded = False
        self._loading = False

    def register(self, cls: type[Skill]) -> None:
        name = cls.__dict__["name"]
        if not isinstance(name, str) or not name or name != name.upper():
            raise TypeError(f"skill name {name!r} of {cls.__qualname__} must be upper-case")
        old = self._skills.get(name)
        if old is not None and (old.__module__, old.__qualname__) != (
                cls.__module__, cls.__qualname__):
            raise TypeError(f"skill name {name!r} is used by {old.__module__}."
                            f"{old.__qualname__} and {cls.__module__}.{cls.__qualname__}")
        if not (isinstance(cls.Args, type) and issubclass(cls.Args, BaseModel)):
            raise TypeError(f"{cls.__qualname__}.Args must be a pydantic model")
        if cls.Args.model_config.get("extra") != "forbid":
            raise TypeError(f"{cls.__qualname__}.Args must forbid extra keys")
        self._skills[name] = cls  # a re-imported module replaces its own classes

    def unregister(self, name: str) -> None:
        """Forget a skill (tests that define throw-away skills)."""
        self._skills.pop(name, None)

    def load(self) -> None:
        """Import every skill module of the package once (registration side effect)."""
        if self._loaded or self._loading:
            return
        self._loading = True  # a module that looks a skill up while importing
        try:
            pkg = importlib.import_module(self._package)
            for info in pkgutil.iter_modules(pkg.__path__):
                if info.name != "base" and not info.name.startswith("_"):
                    importlib.import_module(f"{self._package}.{info.name}")
            self._loaded = True  # only once every module imported: a failed import is retried
        finally:
            self._loading = False

    def _load_for(self, name: str) -> None:
        """Import the module that defines skill ``name``, found by its ``name = "NAME"``
        line (a plan of test skills need not import the perception the others pull in);
        every module when no file says so or that one did not register it."""
        if self._loaded or self._loading:
            return
        pkg = importlib.import_module(self._package)
        for info in pkgutil.iter_modules(pkg.__path__):
            if info.name == "base" or info.name.startswith("_") or info.ispkg:
                continue
            spec = importlib.util.find_spec(f"{self._package}.{info.name}")
            try:
                with open(spec.origin or "", encoding="utf-8") as f:  # type: ignore[union-attr]
                    text = f.read()
            except (OSError, AttributeError):
                break
            if f'name = "{name}"' in text:
                importlib.import_module(f"{self._package}.{info.name}")
                break
        if name not in self._skills:
            self.load()

    def get(self, name: str) -> type[Skill]:
        """The skill class called ``name``; KeyError names the known skills."""
        if name not in self._skills:
            self._load_for(name)
        try:
            return self._skills[name]
        except KeyError:
            known = ", ".join(self.names()) or "none"
            raise KeyError(f"unknown skill {name!r}; known skills: {known}") from None

    def names(self, *, testing: bool = True) -> list[str]:
        """Sorted names of the registered skills (without test doubles if asked)."""
        self.load()
        return sorted(n for n, c in self._skills.items() if testing or not c.testing)

    def __contains__(self, name: object) -> bool:
        if name not in self._skills and isinstance(name, str):  # as get: import what defines it
            self._load_for(name)
        return name in self._skills


registry = Registry()
"""The one skill registry."""

"""Campaign files: which plans, scenes, fault sets and seeds make up a campaign.

A campaign file (YAML) is validated like a plan (every error one
``file:line:column: message``), then *prepared*: every file it names is read once
and its contents kept (scenes, scene families and fault sets travel with the trials,
so a resume, or a worker on another machine, reads nothing the user may have changed
since). The prepared campaign expands, always in the same order, into trials: seed
by seed, each seed's plan x scene x fault set. Each trial has a stable key, a hash
of what defines it (plan as named, its parameters, scene or family and scene seed,
fault set, seed), which ``resume`` and comparisons of two campaigns match on.

Format: docs/campaigns.md ("The campaign file").
"""

from __future__ import annotations

import hashlib
import json
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from planexec.errors import CampaignError, InputError
from planexec.units import Duration
from planexec.yamlio import Marks, load_yaml, validation_error

SCENES, FAULTS, TRIALS = "scenes", "faults", "trials"
"""Sub-folders of a campaign folder: scene files, fault files, per-trial files."""
DEFAULT_TIMEOUT = 600.0
Scalar = str | int | float | bool


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class PlanEntry(_Model):
    """A plan and the ``-p`` values it runs with in every trial."""

    plan: str = Field(min_length=1)
    """A bundled plan's name (``stack``) or a file (relative to the campaign file)."""
    params: dict[str, Scalar] = Field(default_factory=dict)


class SceneEntry(_Model):
    """A scene file, or a scene family drawn anew for every seed."""

    file: str | None = None
    """A scene file (relative to the campaign file) or a bundled scene's name."""
    family: str | None = None
    """A family file (relative to the campaign file) or a bundled family's name."""

    @model_validator(mode="after")
    def _one(self) -> SceneEntry:
        if (self.file is None) == (self.family is None):
            raise ValueError("a scene is either file: or family:")
        return self


class FaultEntry(_Model):
    """A fault file, or fault templates crossed with triggers (one fault set each)."""

    file: str | None = None
    """A fault file (relative to the campaign file) or a bundled one's name."""
    templates: list[dict[str, Any]] | None = Field(default=None, min_length=1)
    """Faults without their trigger (``{kind: arm_stop, command: move_to}``)."""
    triggers: list[dict[str, Any]] | None = Field(default=None, min_length=1)
    """Trigger fields (``{occurrence: 3}``, ``{probability: 0.05}``): each template with
    each trigger is one fault set."""
    name: str | None = None
    """What the fault sets are called (default: the file's stem, the template's kind)."""
    seed: int | None = None
    """The fault file's seed for probability triggers (default: the trial's seed)."""

    @model_validator(mode="after")
    def _one(self) -> FaultEntry:
        if (self.file is None) == (self.templates is None):
            raise ValueError("a fault set is either file: or templates: (with triggers:)")
        if self.triggers is not None and self.templates is None:
            raise ValueError("triggers: need templates:")
        return self


class Seeds(_Model):
    """The trials' seeds: ``count`` from ``base``, ``range: [first, stop)`` or a list.
    A bare number N is ``{count: N}`` (seeds 0...N-1), a bare list is ``{list: [...]}``."""

    count: int | None = Field(default=None, ge=1)
    base: int = 0
    range: tuple[int, int] | None = None
    listed: list[int] | None = Field(default=None, min_length=1, alias="list")

    @model_validator(mode="before")
    @classmethod
    def _short(cls, data: Any) -> Any:
        if isinstance(data, int) and not isinstance(data, bool):
            return {"count": data}
        if isinstance(data, list):
            return {"list": data}
        return data

    @model_validator(mode="after")
    def _one(self) -> Seeds:
        if sum(v is not None for v in (self.count, self.range, self.listed)) != 1:
            raise ValueError("seeds are a count N, a list, {count: N, base: B} or "
                             "{range: [first, stop]}")
        if self.range is not None and self.range[1] <= self.range[0]:
            raise ValueError("a range [first, stop] needs stop > first")
        return self

    def values(self) -> list[int]:
        if self.range is not None:
            return [*range(*self.range)]
        if self.listed is not None:
            return [*self.listed]
        return [*range(self.base, self.base + (self.count or 0))]


Keeping = Literal["all", "failures", "none"]


class Keep(_Model):
    """Which trials keep their report JSON and trace in ``trials/KEY/``: ``failures``
    are the trials that did not reach (a). The drawn scene and the fault file are
    always kept (the rerun command needs them)."""

    reports: Keeping = "all"
    traces: Keeping = "failures"


def _no_faults() -> list[FaultEntry | None]:
    """The default fault sets: one, of no faults."""
    return [None]


class CampaignSpec(_Model):
    """A campaign file."""

    campaign: str | None = Field(default=None, min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    """Its name (default: the file's stem); output folders are named after it."""
    description: str = ""
    plans: list[PlanEntry] = Field(min_length=1)
    """A bare string is a plan with no parameters."""
    scenes: list[SceneEntry] = Field(default_factory=lambda: [SceneEntry(family="default")],
                                     min_length=1)
    """Default: the ``default`` family. A bare string is a scene file."""
    faults: list[FaultEntry | None] = Field(default_factory=_no_faults, min_length=1)
    """Fault sets; ``none`` (or null) is a set of no faults. A bare string is a file."""
    seeds: Seeds
    timeout: Duration = Field(default=DEFAULT_TIMEOUT, gt=0.0)
    """A trial running longer (wall clock) is stopped and recorded as ``timeout``."""
    workers: int | None = Field(default=None, ge=1)
    """Processes (local engine) or tasks in flight (Ray); default: the cores."""
    engine: Literal["local", "ray"] = "local"
    address: str | None = None
    """The Ray cluster's address (default: a local Ray)."""
    keep: Keep = Keep()
    plan_dirs: list[str] = Field(default_factory=list)
    """Folders where sub-plan names are looked up (``planexec --plans``)."""
    skills: list[str] = Field(default_factory=list)
    """Modules imported to register more skills (``planexec --skills``)."""
    policy: str | None = None
    """A routing policy file (default: the built-in one)."""

    @field_validator("plans", "scenes", "faults", mode="before")
    @classmethod
    def _bare(cls, items: Any, info: Any) -> Any:
        """A bare string is the entry's file (``stack`` -> ``{plan: stack}``)."""
        if not isinstance(items, list):
            return items
        key = {"plans": "plan", "scenes": "file", "faults": "file"}[info.field_name]
        return [None if info.field_name == "faults" and v == "none" else
                {key: v} if isinstance(v, str) else v for v in items]

    def seed_values(self) -> list[int]:
        return self.seeds.values()


def campaign_schema() -> dict[str, Any]:
    """The JSON Schema of campaign files (``planexec campaign schema``)."""
    from planexec.plan.schema import SCHEMA_DIALECT, quantity_schema

    schema = CampaignSpec.model_json_schema()
    timeout = schema["properties"]["timeout"]
    schema["properties"]["timeout"] = {**quantity_schema("time"),
                                       "default": timeout.get("default"),
                                       "description": "seconds a trial may run (wall clock)"}
    props = schema["properties"]
    for name in ("plans", "scenes", "faults"):  # a bare string is the entry's file
        items = props[name]["items"]
        props[name]["items"] = {"anyOf": [{"type": "string"}, *items.get("anyOf", [items])]}
    seeds = props["seeds"]
    props["seeds"] = {"anyOf": [{"type": "integer", "minimum": 1},
                                {"type": "array", "items": {"type": "integer"}, "minItems": 1},
                                {k: v for k, v in seeds.items() if k != "description"}],
                      "description": "a count N (seeds 0...N-1), a list, {count, base} or "
                                     "{range: [first, stop]}"}
    schema["$schema"] = SCHEMA_DIALECT
    schema["title"] = "planexec campaign file"
    return schema


# ----------------------------------------------------------------- trials


@dataclass(frozen=True)
class TrialJob:
    """One trial as a worker runs it: plain data (pickled to a process or a Ray task)."""

    key: str
    idx: int
    campaign_id: str
    plan: str
    """The plan as the campaign names it."""
    plan_path: str
    params: dict[str, str]
    """The campaign's ``-p`` values (a family may draw more)."""
    seed: int
    scene_file: str
    """Where the scene is kept, relative to the campaign folder."""
    scene: str | None = None
    """The scene's name when it is a file (else None: drawn from ``family``)."""
    scene_text: str | None = None
    family: str | None = None
    family_data: dict[str, Any] | None = None
    scene_seed: int | None = None
    faults: str | None = None
    fault_file: str | None = None
    fault_spec: dict[str, Any] | None = None
    timeout: float = DEFAULT_TIMEOUT
    keep: dict[str, str] = field(default_factory=lambda: {"reports": "all",
                                                          "traces": "failures"})
    plan_dirs: tuple[str, ...] = ()
    skills: tuple[str, ...] = ()
    policy: str | None = None
    folder: str = "."
    """The campaign folder on the machine that started it (names files in reports)."""


def trial_key(*, plan: str, params: Mapping[str, str], scene: str | None, family: str | None,
              scene_seed: int | None, faults: str | None, seed: int) -> str:
    """The stable id of a trial: a hash of what defines it, as the campaign names it."""
    ident = {"plan": plan, "params": dict(sorted(params.items())), "scene": scene,
             "family": family, "scene_seed": scene_seed, "faults": faults, "seed": seed}
    return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]


def expand(prepared: Mapping[str, Any], campaign_id: str, folder: Path) -> list[TrialJob]:
    """The trials of a prepared campaign, in campaign order (idx 0, 1, ...)."""
    jobs: list[TrialJob] = []
    for seed in prepared["seeds"]:
        for plan in prepared["plans"]:
            for scene in prepared["scenes"]:
                for fs in prepared["fault_sets"]:
                    family = scene.get("family")
                    scene_seed = seed if family else None
                    key = trial_key(plan=plan["ref"], params=plan["params"],
                                    scene=scene.get("name"), family=family,
                                    scene_seed=scene_seed, faults=fs["name"], seed=seed)
                    scene_file = (f"{SCENES}/{_safe(family)}-{seed}.yaml" if family
                                  else scene["file"])
                    jobs.append(TrialJob(
                        key=key, idx=len(jobs), campaign_id=campaign_id, plan=plan["ref"],
                        plan_path=plan["path"], params=dict(plan["params"]), seed=seed,
                        scene_file=scene_file, scene=scene.get("name"),
                        scene_text=scene.get("text"), family=family,
                        family_data=scene.get("data"), scene_seed=scene_seed,
                        faults=fs["name"], fault_file=fs.get("file"),
                        fault_spec=fs.get("spec"), timeout=float(prepared["timeout"]),
                        keep=dict(prepared["keep"]), plan_dirs=tuple(prepared["plan_dirs"]),
                        skills=tuple(prepared["skills"]), policy=prepared.get("policy"),
                        folder=str(folder.resolve())))
    return jobs


# ----------------------------------------------------------------- loading


def _safe(name: str) -> str:
    """A file-name-safe form of a scene or fault set name."""
    return re.sub(r"[^A-Za-z0-9_.@=+-]+", "_", name).strip("._") or "unnamed"


@dataclass
class LoadedCampaign:
    """A validated campaign file with every file it names read (``prepared``) and the
    files to write into the campaign folder (relative path -> text)."""

    spec: CampaignSpec
    name: str
    prepared: dict[str, Any]
    files: dict[str, str]
    source: str
    text: str | None = None


def load_campaign(source: str | Path, *, text: str | None = None) -> LoadedCampaign:
    """Read, validate and prepare a campaign file; errors are located in it."""
    data, marks = load_yaml(source, text=text, error_cls=CampaignError)
    base = Path(source).resolve().parent if text is None else Path.cwd()
    loaded = campaign_from_data(data, marks, base, default_name=Path(str(source)).stem)
    loaded.text = text if text is not None else Path(source).read_text(encoding="utf-8")
    return loaded


def campaign_from_data(data: Any, marks: Marks, base: Path, *, default_name: str
                       ) -> LoadedCampaign:
    """A prepared campaign from parsed YAML (or a dict the short form builds)."""
    if not isinstance(data, dict):
        raise marks.error(CampaignError, "a campaign file is a mapping (plans, scenes, "
                          "faults, seeds, ...)")
    try:
        spec = CampaignSpec.model_validate(data)
    except ValidationError as exc:
        raise validation_error(exc, marks, CampaignError) from None
    return _Preparer(spec, marks, base).prepare(spec.campaign or _safe(default_name))


class _Preparer:
    """Checks everything a campaign file names and reads it once."""

    def __init__(self, spec: CampaignSpec, marks: Marks, base: Path) -> None:
        self.spec = spec
        self.marks = marks
        self.base = base
        self.files: dict[str, str] = {}

    def _path(self, ref: str) -> str:
        """``ref`` relative to the campaign file when such a file exists there."""
        p = Path(ref)
        if not p.is_absolute() and (self.base / p).exists():
            return str((self.base / p).resolve())
        return str(p.resolve()) if p.exists() else ref

    def _fail(self, message: str, *path: str | int, key: bool = False) -> InputError:
        return self.marks.error(CampaignError, message, path, key=key)

    def prepare(self, name: str) -> LoadedCampaign:
        from planexec.exec import load_policy

        spec = self.spec
        dirs = [self._path(d) for d in spec.plan_dirs]
        for i, d in enumerate(dirs):
            if not Path(d).is_dir():
                raise self._fail(f"plan folder {spec.plan_dirs[i]!r} not found", "plan_dirs", i)
        self._import_skills()
        policy = None
        if spec.policy is not None:
            policy = self._path(spec.policy)
            load_policy(policy)  # its own errors, located in it
        seeds = spec.seed_values()
        if len(set(seeds)) != len(seeds):
            raise self._fail("a seed is listed twice", "seeds")
        prepared = {
            "campaign": name, "description": spec.description,
            "plans": [self._plan(i, p, dirs) for i, p in enumerate(spec.plans)],
            "scenes": [self._scene(i, s) for i, s in enumerate(spec.scenes)],
            "fault_sets": [fs for i, f in enumerate(spec.faults) for fs in self._faults(i, f)],
            "seeds": seeds, "timeout": spec.timeout, "keep": spec.keep.model_dump(),
            "plan_dirs": dirs, "skills": list(spec.skills), "policy": policy,
            "engine": spec.engine, "workers": spec.workers, "address": spec.address,
        }
        self._unique(prepared)
        self._check_objects(prepared, dirs)
        return LoadedCampaign(spec, name, prepared, self.files, self.marks.file)

    def _check_objects(self, prepared: Mapping[str, Any], dirs: list[str]) -> None:
        """Every object each plan names is in each scene it runs on (a family: its first
        seed's draw, with the task values it gives the plan), as ``planexec run`` checks
        before the arm moves: one located message, not a campaign of failed trials."""
        from planexec.families import Family
        from planexec.hw.sim.scene import load_scene
        from planexec.plan import load_plan
        from planexec.plan.objects import check_object_names

        first_seed = prepared["seeds"][0] if prepared["seeds"] else 0
        for scene in prepared["scenes"]:
            drawn = None
            if "family" in scene:
                drawn = Family.from_json(scene["data"]).draw(first_seed)
                known = [str(o["name"]) for o in drawn.scene.get("objects") or []]
                where = f"scene family {scene['family']} (seed {first_seed})"
            else:
                known = [o.spec.name for o in load_scene(scene["source"]).objects]
                where = f"scene {scene['name']}"
            for plan_entry in prepared["plans"]:
                params = dict(plan_entry["params"])
                plan = load_plan(plan_entry["path"], dirs, overrides=params,
                                 require_params=False)
                if drawn is not None:
                    params = {**drawn.params_for(plan), **params}
                    plan = load_plan(plan_entry["path"], dirs, overrides=params,
                                     require_params=False)
                try:
                    check_object_names(plan, known, params)
                except InputError as exc:
                    raise self._fail(f"plan {plan_entry['ref']} on {where}: {exc.message}",
                                     "plans", plan_entry["entry"], "plan") from None

    def _import_skills(self) -> None:
        import importlib

        for i, module in enumerate(self.spec.skills):
            try:
                importlib.import_module(module)
            except ImportError as exc:
                raise self._fail(f"skills module {module!r} cannot be imported ({exc})",
                                 "skills", i) from None

    def _plan(self, i: int, entry: PlanEntry, dirs: list[str]) -> dict[str, Any]:
        from planexec.bundled import BUILTIN_PLANS, find_plan_file
        from planexec.plan import load_plan
        from planexec.plan.params import param_text

        at = ("plans", i, "plan")
        path = self._path(entry.plan)
        if not Path(path).is_file():
            path = find_plan_file(entry.plan)
        if not Path(path).is_file():
            raise self._fail(f"plan {entry.plan!r} not found (a file, or a bundled plan's "
                             "name)", *at)
        plan = load_plan(path, dirs, require_params=False)  # its own errors, located in it
        params = {k: param_text(v) for k, v in entry.params.items()}
        for k in params:
            if k not in plan.params:
                raise self._fail(f"plan {plan.name} has no parameter {k!r} (it has: "
                                 f"{', '.join(plan.params) or 'none'})", "plans", i, "params", k,
                                 key=True)
        try:
            load_plan(path, dirs, overrides=params, require_params=False)
        except InputError as exc:
            raise self._fail(exc.message, "plans", i, "params") from None
        bundled = Path(path).resolve().parent == BUILTIN_PLANS
        return {"ref": entry.plan, "path": str(Path(path).resolve()), "params": params,
                "bundled": bundled, "entry": i}

    def _scene(self, i: int, entry: SceneEntry) -> dict[str, Any]:
        from planexec.bundled import find_scene_file
        from planexec.hw.sim.scene import load_scene
        from planexec.yamlio import read_text

        at = ("scenes", i, "file" if entry.file else "family")
        if entry.family is not None:
            from planexec.families import find_family_file, load_family

            ref = self._path(entry.family)
            try:
                family_file = find_family_file(ref)
            except InputError as exc:
                raise self._fail(exc.message, *at) from None
            family = load_family(family_file)
            return {"family": family.name, "data": family.to_json(), "ref": entry.family,
                    "entry": i}
        assert entry.file is not None
        path = self._path(entry.file)
        if not Path(path).is_file():
            path = find_scene_file(entry.file) or entry.file
        if not Path(path).is_file():
            raise self._fail(f"scene {entry.file!r} not found (a file, or a bundled scene's "
                             "name)", *at)
        load_scene(path)  # its own errors, located in it
        name = Path(entry.file).stem
        rel = f"{SCENES}/{_safe(name)}.yaml"
        text = read_text(path, CampaignError, "scene file")
        self.files[rel] = text
        return {"name": name, "file": rel, "text": text, "source": str(Path(path).resolve()),
                "entry": i}

    def _faults(self, i: int, entry: FaultEntry | None) -> list[dict[str, Any]]:
        from planexec.bundled import find_fault_file
        from planexec.hw.sim.faults import load_faults
        from planexec.yamlio import read_text

        if entry is None:
            return [{"name": None, "entry": i}]
        at = ("faults", i, "file" if entry.file else "templates")
        if entry.file is not None:
            path = self._path(entry.file)
            if not Path(path).is_file():
                path = find_fault_file(entry.file) or entry.file
            if not Path(path).is_file():
                raise self._fail(f"fault file {entry.file!r} not found (a file, or a bundled "
                                 "fault file's name)", *at)
            load_faults(path)  # its own errors, located in it
            data, _ = load_yaml(path)
            name = entry.name or Path(entry.file).stem
            rel = f"{FAULTS}/{_safe(name)}.yaml"
            self.files[rel] = read_text(path, CampaignError, "fault file")
            return [{"name": name, "file": rel, "spec": data, "entry": i}]
        import yaml

        out = []
        assert entry.templates is not None
        for j, template in enumerate(entry.templates):
            for k, trigger in enumerate(entry.triggers or [{}]):
                fault = {**template, **trigger}
                spec: dict[str, Any] = {"faults": [fault]}
                if entry.seed is not None:
                    spec["seed"] = entry.seed
                self._check_fault(spec, i, (j, template), (k, trigger))
                head = entry.name or str(template.get("kind", "fault"))
                if len(entry.templates) > 1 and entry.name:
                    head = f"{head}.{template.get('kind')}"
                name = f"{head}@{_trigger_text(trigger)}" if trigger else head
                rel = f"{FAULTS}/{_safe(name)}.yaml"
                self.files[rel] = (f"# campaign fault set {name}\n"
                                   + yaml.safe_dump(spec, sort_keys=False))
                out.append({"name": name, "file": rel, "spec": spec, "entry": i})
        return out

    def _check_fault(self, spec: dict[str, Any], i: int, template: tuple[int, dict],
                     trigger: tuple[int, dict]) -> None:
        """A template x trigger that is no valid fault: located at the offending key."""
        from planexec.hw.sim.faults import FaultFile

        try:
            FaultFile.model_validate(spec)
        except ValidationError as exc:
            err = exc.errors()[0]
            names = [p for p in err.get("loc", ()) if isinstance(p, str)]
            name = names[-1] if names else None
            (j, tmpl), (k, trig) = template, trigger
            if name is not None and name in trig:
                at: tuple[str | int, ...] = ("faults", i, "triggers", k, name)
            elif name is not None and name in tmpl:
                at = ("faults", i, "templates", j, name)
            else:
                at = ("faults", i, "templates", j)
            msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
            unknown = err.get("type") == "extra_forbidden"
            raise self._fail(f"fault {tmpl.get('kind', '?')}: {name + ': ' if name else ''}"
                             f"{'unknown key' if unknown else msg}", *at, key=unknown) from None

    def _unique(self, prepared: dict[str, Any]) -> None:
        """Every plan (with its parameters), scene and fault set once."""
        checks = (
            ("plans", prepared["plans"], lambda p: (p["ref"], tuple(sorted(p["params"].items()))),
             lambda p: f"plan {p['ref']} (with these parameters)"),
            ("scenes", prepared["scenes"], lambda s: s.get("name") or ("family", s["family"]),
             lambda s: f"scene {s['name']}" if "name" in s else f"family {s['family']}"),
            ("faults", prepared["fault_sets"], lambda f: f["name"],
             lambda f: f"fault set {f['name'] or 'none'}"))
        for where, items, key, label in checks:
            seen: set[Any] = set()
            for item in items:
                if key(item) in seen:
                    raise self._fail(f"{label(item)} is listed twice", where, item["entry"])
                seen.add(key(item))


def _trigger_text(trigger: Mapping[str, Any]) -> str:
    return ",".join(f"{k}={str(v).replace(' ', '')}" for k, v in trigger.items())


__all__ = ["CampaignSpec", "LoadedCampaign", "TrialJob", "campaign_from_data",
           "campaign_schema", "expand", "load_campaign", "trial_key"]

# PYTHON_ARGCOMPLETE_OK
"""The ``planexec`` command: validate, run, skills, schema, graph, explain.

Shell completion (``pip install 'planexec[completion]'``, then ``eval
"$(register-python-argcomplete planexec)"``) completes commands, options, bundled plan
names and skill names; argcomplete is imported only while the shell asks.

Exit codes: 0 the plan succeeded (or the command did its job), 1 the plan
failed or aborted, 2 invalid input (one ``file:line:column: message`` line on
stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import gc
import importlib
import json
import logging
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from planexec.bundled import BUILTIN_PLANS, DEFAULT_SCENE, find_plan_file, find_scene_file
from planexec.errors import InputError, MissingComponentError
from planexec.session import simulator_class as _simulator_class
from planexec.view import cli as view_cli

log = logging.getLogger(__name__)

EXIT_OK, EXIT_FAILED, EXIT_INPUT = 0, 1, 2
LONG_COMMANDS = ("campaign", "view", "export")
"""Commands whose work is long (trials, a viewer): start-up ends before they start."""


class _Startup:
    """The cyclic garbage collector is off while a command starts up: what start-up
    allocates (modules, pydantic models, the plan, the rig) lives as long as the run, so
    the collector finds nothing in it but would traverse it all, over and over.
    :meth:`over` (the rig is built) freezes it, so that no later collection traverses it
    either, and turns the collector back on. When the command is the whole process
    (``keep_frozen``) it stays frozen to the exit: the interpreter's exit-time collection
    skips it too (-7 % instructions of a ``--hardware none`` run, gc.freeze's docs
    describe the idea); an in-process caller gets its collector back as it was."""

    def __init__(self, keep_frozen: bool) -> None:
        self.keep_frozen = keep_frozen
        self.paused = gc.isenabled()
        self.frozen = False
        if self.paused:
            gc.disable()

    def over(self) -> None:
        if self.paused:
            self.paused = False
            gc.freeze()
            self.frozen = True
            gc.enable()

    def close(self) -> None:
        self.over()
        if self.frozen and not self.keep_frozen:
            gc.unfreeze()


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (kept apart from the logic so help and docs agree)."""
    p = argparse.ArgumentParser(
        prog="planexec",
        description="Run declarative hand-eye task plans with explicit failure handling.")
    p.add_argument("--plans", action="append", default=[], metavar="DIR",
                   help="folder where plan names are looked up (repeatable)")
    p.add_argument("--skills", action="append", default=[], metavar="MODULE",
                   help="import MODULE to register more skills (repeatable)")
    p.add_argument("--version", action=_VersionAction, nargs=0,
                   help="show program's version number and exit")
    p.add_argument("-v", "--verbose", action="count", default=0, help="log more")
    p.add_argument("--debug", action="store_true",
                   help="show tracebacks of internal errors")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    v = sub.add_parser("validate", help="check plan files without running them")
    v.add_argument("plans", nargs="+", metavar="PLAN").completer = _plan_completer  # type: ignore[attr-defined]

    r = sub.add_parser("run", help="run a plan")
    r.add_argument("plan", metavar="PLAN").completer = _plan_completer  # type: ignore[attr-defined]
    r.add_argument("--scene", metavar="FILE", help="scene file (default: the built-in scene)")
    r.add_argument("-p", dest="params", action="append", default=[], metavar="NAME=VALUE",
                   help="set a plan parameter (repeatable)")
    r.add_argument("--faults", metavar="FILE", help="fault-injection file")
    r.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    r.add_argument("--trace", metavar="FILE", help="write the JSON-lines trace here")
    r.add_argument("--report", metavar="FILE", help="write the run report (JSON) here")
    r.add_argument("--world-state", metavar="FILE",
                   help="start from this saved world model if it exists; save it after")
    r.add_argument("--hardware", choices=("sim", "none"), default="sim",
                   help="sim: the DART simulation (default); none: test doubles, to try a "
                        "plan's control flow, starting from the scene's believed objects "
                        "(or --world FILE)")
    r.add_argument("--world", metavar="FILE",
                   help="with --hardware none: start from this world model (JSON, as "
                        "--world-state saves it) instead of the scene's believed objects")
    r.add_argument("--policy", metavar="FILE", help="routing policy (default: built-in)")
    r.add_argument("--record", metavar="DIR",
                   help="save the camera frames the robot looked at: one PNG per feedback "
                        "measurement (windows and found features drawn, with a legend and "
                        "the error against its threshold), its top-down view, and run.gif")
    r.add_argument("-q", "--quiet", action="store_true",
                   help="no progress lines, only the summary")
    r.add_argument("--max-steps", type=_positive_int, metavar="N",
                   help="stop the run safely after N skill calls and loop iterations "
                        "(default: the plan's limits, else 10000)")
    r.add_argument("--max-sim-time", type=_duration, metavar="S",
                   help="stop the run safely after S simulated seconds, e.g. '30 min' "
                        "(default: the plan's limits, else 1 h)")
    r.add_argument("--max-wall-time", type=_duration, metavar="S",
                   help="stop the run safely after S seconds of real time "
                        "(default: the plan's limits, else 10 min)")
    view_cli.add_run_flags(r)

    s = sub.add_parser("skills", help="list the skills plans can call, or show one in full")
    s.add_argument("skill", nargs="?", metavar="SKILL",  # completer set below
                   help="show this skill in full: what it does, thesis sections, each "
                        "argument's type, unit, default and description, guards, "
                        "idempotence, failure codes, world-model reads and writes")
    s._actions[-1].completer = _skill_completer  # type: ignore[attr-defined]
    s.add_argument("--all", action="store_true", help="include the test-double skills")
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")
    s.add_argument("--markdown", action="store_true",
                   help="print the skill reference (docs/skills.md) as Markdown")

    sub.add_parser("schema", help="print the JSON Schema of plan files")

    pl = sub.add_parser("plans", help="list the bundled plans (their goals and parameters); "
                                      "show one, or copy one out to edit")
    plsub = pl.add_subparsers(dest="plans_action", metavar="ACTION")
    show = plsub.add_parser("show", help="print a bundled plan")
    show.add_argument("name", metavar="NAME").completer = _bundled_completer  # type: ignore[attr-defined]
    cp = plsub.add_parser("copy", help="write a bundled plan to a file to edit")
    cp.add_argument("name", metavar="NAME").completer = _bundled_completer  # type: ignore[attr-defined]
    cp.add_argument("dest", nargs="?", metavar="DEST",
                    help="file or folder (default: ./NAME.yaml)")
    cp.add_argument("--force", action="store_true", help="replace DEST if it exists")

    g = sub.add_parser("graph", help="print a plan as a Mermaid flowchart")
    g.add_argument("plan", metavar="PLAN").completer = _plan_completer  # type: ignore[attr-defined]
    g.add_argument("--expand", action="store_true",
                   help="inline the plans it calls (default: one node each)")
    g.add_argument("--policy", metavar="FILE",
                   help="routing policy whose routes are drawn (default: built-in)")
    g.add_argument("--no-policy", action="store_true",
                   help="leave out the policy's routes")

    e = sub.add_parser("explain", help="explain a run from its trace")
    e.add_argument("trace", metavar="TRACE")
    view_cli.add_commands(sub)

    from planexec.campaign import cli as campaign_cli

    campaign_cli.add_parser(sub)
    return p


def _bundled_completer(prefix: str, **_: Any) -> list[str]:
    """Bundled plan names (shell completion)."""
    from planexec.bundled import plan_names

    return [n for n in plan_names() if n.startswith(prefix)]


def _plan_completer(prefix: str, **_: Any) -> list[str]:
    """Plan files here and bundled plan names (shell completion)."""
    folder, _sep, stem = prefix.rpartition("/")
    here = Path(folder or ".")
    files = ([str(Path(folder) / p.name) if folder else p.name for p in here.iterdir()
              if p.name.startswith(stem) and (p.suffix in (".yaml", ".yml") or p.is_dir())]
             if here.is_dir() else [])
    return sorted(files) + _bundled_completer(prefix)


def _skill_completer(prefix: str, **_: Any) -> list[str]:
    """Skill names (shell completion)."""
    from planexec.skills.base import registry

    return [n for n in registry.names(testing=True) if n.startswith(prefix.upper())]


def _complete(parser: argparse.ArgumentParser) -> None:
    """Answer the shell's completion request, if this is one (the optional argcomplete
    extra); a normal run imports nothing for it."""
    if "_ARGCOMPLETE" not in os.environ:
        return
    try:
        import argcomplete
    except ImportError:  # the extra is not installed: no completion, no error
        return
    argcomplete.autocomplete(parser)


class _VersionAction(argparse.Action):
    """``--version``: the version is looked up only when asked (importlib.metadata costs
    ~30 ms that every other command would pay at start-up)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        print(f"planexec {_version()}")
        parser.exit()


def _version() -> str:
    """The installed distribution's version (the package's own when not installed)."""
    from importlib import metadata

    try:
        return metadata.version("planexec")
    except metadata.PackageNotFoundError:  # pragma: no cover - run from a source tree
        from planexec import __version__

        return __version__


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected at least 1, got {value}")
    return value


def _duration(text: str) -> float:
    from planexec.units import parse_quantity

    try:
        value = parse_quantity(text, "time")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive time, got {text!r}")
    return value


def _run_limits(opts: argparse.Namespace) -> Any:
    """The command line's run budget (None where a flag is not given)."""
    from planexec.plan.models import Limits

    return Limits(max_steps=opts.max_steps, max_sim_time=opts.max_sim_time,
                  max_wall_time=opts.max_wall_time)


# ------------------------------------------------------------------- commands


def _load(path: str, opts: argparse.Namespace, overrides: dict[str, Any] | None = None,
          *, require_params: bool = True) -> Any:
    from planexec.plan import load_plan

    return load_plan(path, library_dirs=opts.plans, overrides=overrides or {},
                     require_params=require_params)


def cmd_validate(opts: argparse.Namespace) -> int:
    bad = 0
    for path in opts.plans:
        try:
            plan = _load(path, opts, require_params=False)  # sub-plans get args from callers
        except InputError as exc:
            print(str(exc), file=sys.stderr)
            bad += 1
            continue
        bundled = " (the bundled plan)" if find_plan_file(path) != str(path) else ""
        print(f"{path}: ok (plan {plan.name}, {len(plan.steps)} steps){bundled}")
    return EXIT_INPUT if bad else EXIT_OK


def make_rig(kind: str, *, scene: str | dict[str, Any] | None = None,
             faults: str | None = None, seed: int = 0, world_state: str | None = None) -> Any:
    """The rig of ``planexec run`` (:func:`planexec.session.build_rig`): the CLI, not
    the executor, touches the simulator (the wall)."""
    from planexec.session import build_rig

    return build_rig(scene, faults=faults, seed=seed, world_state=world_state, hardware=kind)


def save_memory(world_state: str, rig: Any, run_state: Any) -> None:
    """Save what this run knows for the next (``--world-state FILE``): the world model,
    merged under the file's lock with what other runs saved meanwhile, and the camera
    model if calibration made one in this run and the height shift
    (planexec.memory.save)."""
    from planexec import memory

    memory.save(world_state, rig.world, run_state.camera,
                height_shift=run_state.height_shift)


def _missing_for_run(opts: argparse.Namespace) -> None:
    """Name everything a run lacks in one message (before loading anything heavy)."""
    missing: list[str] = []
    if opts.hardware == "sim":
        try:
            _simulator_class()
        except MissingComponentError as exc:
            missing.append(exc.message)
    if not Path(opts.plan).exists():
        missing.append(f"the plan file {opts.plan} does not exist")
    else:
        unknown = _unknown_skills(opts.plan)
        if unknown:
            missing.append(f"{opts.plan} calls skills that are not built (or not loaded with "
                           f"--skills): {', '.join(unknown)}")
    if missing:
        raise MissingComponentError("cannot run: " + "; ".join(missing))


def _unknown_skills(path: str) -> list[str]:
    """Skills the plan file's own steps call that no module registered (sub-plans are
    checked when the plan loads)."""
    from planexec.plan.loader import parse_plan
    from planexec.plan.models import LoopStep, SkillStep, Step
    from planexec.skills.base import registry

    try:
        plan, _ = parse_plan(path)
    except InputError:
        return []  # the loader reports it, located
    names: list[str] = []

    def walk(steps: Sequence[Step]) -> None:
        for step in steps:
            if isinstance(step, SkillStep) and step.skill not in registry:
                names.append(step.skill)
            elif isinstance(step, LoopStep):
                walk(step.loop.steps)

    walk(plan.steps)
    return sorted(set(names))


def cmd_run(opts: argparse.Namespace) -> int:
    from planexec.exec import JsonlSink, load_policy
    from planexec.plan.objects import check_object_names
    from planexec.plan.params import parse_overrides
    from planexec.progress import ProgressSink, summary_lines
    from planexec.session import Attachments, run_trial
    from planexec.trial import goal_of

    opts.plan = find_plan_file(opts.plan)
    opts.scene = find_scene_file(opts.scene)
    _missing_for_run(opts)
    given = parse_overrides(opts.params)
    plan = _load(opts.plan, opts, given)
    goal_of(plan)  # a bad goal value is bad input, found before anything moves
    policy = load_policy(opts.policy)
    if opts.record and opts.hardware != "sim":
        raise MissingComponentError("--record needs the simulator (--hardware sim)")
    world = None
    if opts.world is not None:
        if opts.hardware != "none":
            raise InputError("--world is for --hardware none (the simulator's robot starts "
                             "from its own scene analysis; --world-state adds what it learned)")
        from planexec.world import WorldModel

        world = WorldModel.load(opts.world)
    say = None if opts.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    progress = ProgressSink(say)
    sinks: list[Any] = []
    recorders: list[Any] = []
    trace_file: Any = None
    views: Any = None

    def attach(rig: Any) -> Attachments:  # the rig is built: say what runs, record, view
        nonlocal views
        opts.startup.over()
        # every object the plan names is one the robot knows, before the arm moves
        check_object_names(plan, rig.world.state.objects, given)
        if say is not None:
            goal = goal_of(plan)
            where = (Path(opts.scene or DEFAULT_SCENE).name if rig.simulator is not None
                     else f"test doubles (world: {opts.world})" if opts.world
                     else f"test doubles (world: {Path(opts.scene or DEFAULT_SCENE).name}'s "
                          "believed objects)")
            bundled = Path(opts.plan).resolve().parent == BUILTIN_PLANS
            say(f"{plan.name} ({'bundled ' if bundled else ''}{Path(opts.plan).name}) on "
                f"{where}, seed {opts.seed}"
                + (f": {goal.describe()}" if goal is not None else ""))
        if opts.record:
            from planexec.recording import Recorder

            recorders.append(Recorder(opts.record, rig.simulator.truth.frame))
        views = view_cli.RunViews(opts, plan, rig)
        return Attachments(sinks=[*recorders, *views.sinks], watchers=views.watchers)

    try:
        if opts.trace:
            trace_file = JsonlSink(opts.trace)
            sinks.append(trace_file)
        trial = run_trial(plan, scene=opts.scene, faults=opts.faults, seed=opts.seed,
                          world_state=opts.world_state, hardware=opts.hardware,
                          policy=policy, sinks=sinks, progress=progress, attach=attach,
                          limits=_run_limits(opts), world=world)
    except BaseException:
        if views is not None:
            views.stop()
        for recorder in recorders:
            recorder.discard()
        for sink in sinks:
            sink.close()
        if trace_file is not None and trace_file.records and not trace_file.complete:
            print(f"planexec: the run did not finish; its trace so far is in "
                  f"{trace_file.partial} ({opts.trace} is untouched)", file=sys.stderr)
        raise
    run, rig = trial.judged, trial.rig
    recorder = recorders[0] if recorders else None
    try:
        if opts.world_state:
            save_memory(opts.world_state, rig, run.run_state)
    finally:  # the report is written even if the world state could not be saved
        if opts.report:
            _write_atomic(opts.report, json.dumps(run.data, indent=1) + "\n")
    print("\n".join(summary_lines(run.data)))
    if recorder is not None:
        print(f"  recorded {len(recorder.pngs)} measurement pictures (each with its top-down "
              f"view) and run.gif in {opts.record}")
    for line in views.finish():
        print(line)
    if opts.trace and not run.report.ok:
        print(f"  (planexec explain {opts.trace} tells why)")
    views.linger()
    return run.report.exit_code


def _write_atomic(path: str, text: str) -> None:
    """Write ``text`` to ``path`` whole or not at all (planexec.fileio.write_atomic)."""
    from planexec.fileio import write_atomic

    write_atomic(path, text)


def _arg_text(arg: Any) -> str:
    """``name: type`` for a required argument, ``name: type = default`` otherwise."""
    head = f"{arg.name}: {arg.type}"
    return head if arg.default is None else f"{head} = {arg.default.split(' (')[0]}"


def cmd_skills(opts: argparse.Namespace) -> int:
    from planexec.plan import skill_reference as ref
    from planexec.skills.base import registry

    if opts.skill is not None:
        name = opts.skill.upper()
        if name not in registry:
            from planexec.bundled import did_you_mean

            names = registry.names(testing=True)
            raise InputError(f"unknown skill {opts.skill!r}"
                             + (did_you_mean(name, names).replace(" (bundled plans:", " (skills:")))
        facts = ref.skill_facts(registry.get(name))
        print(json.dumps(facts, indent=1) if opts.json else ref.render_text(facts), end="\n"
              if opts.json else "")
        return EXIT_OK
    if opts.markdown:
        print(ref.render_markdown(ref.all_skill_facts(include_testing=True, own=True)), end="")
        return EXIT_OK
    if opts.json:
        print(json.dumps(ref.all_skill_facts(opts.all), indent=1))
        return EXIT_OK
    names = registry.names(testing=opts.all)
    if not names:
        print("no skills registered (--all shows the test doubles)")
        return EXIT_OK
    table = [("NAME", "ARGUMENTS", "GUARDS", "IDEMPOTENT", "FAILURE CODES")]
    for n in names:
        cls = registry.get(n)
        args = ", ".join(_arg_text(a) for a in ref.arguments(cls.Args)) or "-"
        table.append((n, args, ",".join(cls.guards) or "-",
                      "yes" if cls.idempotent else "no",
                      ", ".join(c.code for c in cls.failure_codes) or "-"))
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]) - 1)]
    for row in table:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False)) + "  " + row[-1])
    print("(planexec skills NAME shows one in full: each argument's unit, default and "
          "description, the world-model items it reads and writes)")
    return EXIT_OK


def cmd_schema(opts: argparse.Namespace) -> int:
    from planexec.plan import plan_json_schema

    print(json.dumps(plan_json_schema(), indent=2))
    return EXIT_OK


def cmd_plans(opts: argparse.Namespace) -> int:
    import textwrap

    from planexec.plan import catalog

    if opts.plans_action == "show":
        print(catalog.bundled_plan(opts.name).path.read_text(encoding="utf-8"), end="")
        return EXIT_OK
    if opts.plans_action == "copy":
        target = catalog.copy_plan(opts.name, opts.dest, force=opts.force)
        print(f"wrote {target} (run it with: planexec run {target})")
        return EXIT_OK
    entries = catalog.bundled_plans()
    width = max(len(e.name) for e in entries) + 2
    pad = " " * width
    for i, e in enumerate(entries):
        if i == 0 or (e.plan.goal is None) != (entries[i - 1].plan.goal is None):
            print("tasks (a goal the evaluator checks):" if e.plan.goal is not None
                  else "recovery and helper plans (called by the tasks):")
        print(textwrap.fill(f"{e.plan.plan}: {e.summary}", 100, initial_indent=e.name.ljust(width),
                            subsequent_indent=pad))
        print(f"{pad}goal: {e.goal}")
        print(textwrap.fill(", ".join(e.params()) or "none", 100,
                            initial_indent=f"{pad}params: ", subsequent_indent=pad + "  "))
    print(f"({len(entries)} plans; planexec plans show NAME prints one, planexec plans copy "
          "NAME writes it out to edit; every command takes a bundled plan by its name)")
    return EXIT_OK


def cmd_graph(opts: argparse.Namespace) -> int:
    from planexec.exec import load_policy
    from planexec.plan import plan_to_mermaid

    plan = _load(opts.plan, opts)
    routes = () if opts.no_policy else load_policy(opts.policy).on_failure
    name = f"policy {Path(opts.policy).name}" if opts.policy else "default policy"
    print(plan_to_mermaid(plan, policy=routes, policy_name=name, expand=opts.expand), end="")
    return EXIT_OK


def _judge_fault(entry: Any, code: str, where: str, quit_at: float) -> tuple[bool, str]:
    """The evaluator's judgement of an injected fault against a failure (explain is on
    the robot's side of the wall and never judges the truth itself)."""
    from planexec.evaluator import judge_fault

    judged = judge_fault(entry, code, where, quit_at)
    return judged.justifies, judged.why


def cmd_explain(opts: argparse.Namespace) -> int:
    from planexec.exec.explain import explain
    from planexec.exec.trace import load_trace

    trace = load_trace(opts.trace)
    try:
        text = explain(trace.records, cut=trace.cut, judge=_judge_fault)
    except InputError as exc:  # say which file (it may be TRACE.partial)
        raise InputError(exc.message, file=str(trace.path)) from None
    for note in trace.notes:
        print(f"({note})")
    print(text)
    return EXIT_OK


def cmd_campaign(opts: argparse.Namespace) -> int:
    from planexec.campaign import cli as campaign_cli

    return campaign_cli.command(opts)


COMMANDS = {"validate": cmd_validate, "run": cmd_run, "skills": cmd_skills,
            "schema": cmd_schema, "plans": cmd_plans, "graph": cmd_graph, "explain": cmd_explain,
            "view": view_cli.cmd_view, "export": view_cli.cmd_export,
            "campaign": cmd_campaign}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``planexec`` console script; returns the exit code.

    With ``argv`` None the command line is the program's own (the console script): the
    process ends with the command, and what start-up allocated stays frozen (_Startup).
    planexec uses no pydantic plugins: unless the environment says otherwise, pydantic is
    told so, sparing each process (a campaign's workers too) its scan of every installed
    package's metadata for them (~6 ms); ``PYDANTIC_DISABLE_PLUGINS=`` (empty) lets it look."""
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    startup = _Startup(keep_frozen=argv is None)
    try:
        return _main(argv, startup)
    finally:
        startup.close()


def _main(argv: Sequence[str] | None, startup: _Startup) -> int:
    parser = build_parser()
    _complete(parser)
    opts = parser.parse_args(argv)
    opts.startup = startup
    if opts.command in LONG_COMMANDS:
        startup.over()
    logging.basicConfig(level=logging.WARNING - 10 * min(opts.verbose, 2),
                        format="%(levelname)s %(name)s: %(message)s")
    try:
        for module in opts.skills:
            try:
                importlib.import_module(module)
            except ImportError as exc:
                raise InputError(f"--skills {module}: cannot import it ({exc})") from None
        return COMMANDS[opts.command](opts)
    except InputError as exc:
        print(f"planexec: {exc}" if not exc.location() else str(exc), file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("planexec: interrupted", file=sys.stderr)
        return EXIT_FAILED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # a bug, not bad input: one line unless --debug
        if opts.debug:
            raise
        print(f"planexec: internal error: {type(exc).__name__}: {exc} "
              "(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())


__all__ = ["build_parser", "main"]

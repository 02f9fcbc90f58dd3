"""The ``planexec`` command: validate, run, skills, schema, graph, explain.

Exit codes: 0 the plan succeeded (or the command did its job), 1 the plan
failed or aborted, 2 invalid input (one ``file:line:column: message`` line on
stderr, never a traceback).
"""

from __future__ import annotations

import argparse
import importlib
import json
import logging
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


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (kept apart from the logic so help and docs agree)."""
    p = argparse.ArgumentParser(
        prog="planexec",
        description="Run declarative hand-eye task plans with explicit failure handling.")
    p.add_argument("--plans", action="append", default=[], metavar="DIR",
                   help="folder where plan names are looked up (repeatable)")
    p.add_argument("--skills", action="append", default=[], metavar="MODULE",
                   help="import MODULE to register more skills (repeatable)")
    p.add_argument("-v", "--verbose", action="count", default=0, help="log more")
    p.add_argument("--debug", action="store_true",
                   help="show tracebacks of internal errors")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    v = sub.add_parser("validate", help="check plan files without running them")
    v.add_argument("plans", nargs="+", metavar="PLAN")

    r = sub.add_parser("run", help="run a plan")
    r.add_argument("plan", metavar="PLAN")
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
                   help="sim: the DART simulation (default); none: test doubles")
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

    s = sub.add_parser("skills", help="list the skills plans can call")
    s.add_argument("--all", action="store_true", help="include the test-double skills")
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")

    sub.add_parser("schema", help="print the JSON Schema of plan files")

    g = sub.add_parser("graph", help="print a plan as a Mermaid flowchart")
    g.add_argument("plan", metavar="PLAN")

    e = sub.add_parser("explain", help="explain a run from its trace")
    e.add_argument("trace", metavar="TRACE")
    view_cli.add_commands(sub)

    from planexec.campaign import cli as campaign_cli

    campaign_cli.add_parser(sub)
    return p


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
        print(f"{path}: ok (plan {plan.name}, {len(plan.steps)} steps)")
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
    from planexec.plan.params import parse_overrides
    from planexec.progress import ProgressSink, summary_lines
    from planexec.session import Attachments, run_trial
    from planexec.trial import goal_of

    opts.plan = find_plan_file(opts.plan)
    opts.scene = find_scene_file(opts.scene)
    _missing_for_run(opts)
    plan = _load(opts.plan, opts, parse_overrides(opts.params))
    goal_of(plan)  # a bad goal value is bad input, found before anything moves
    policy = load_policy(opts.policy)
    if opts.record and opts.hardware != "sim":
        raise MissingComponentError("--record needs the simulator (--hardware sim)")
    say = None if opts.quiet else (lambda line: print(line, file=sys.stderr, flush=True))
    progress = ProgressSink(say)
    sinks: list[Any] = []
    recorders: list[Any] = []
    trace_file: Any = None
    views: Any = None

    def attach(rig: Any) -> Attachments:  # the rig is built: say what runs, record, view
        nonlocal views
        if say is not None:
            goal = goal_of(plan)
            where = (Path(opts.scene or DEFAULT_SCENE).name if rig.simulator is not None
                     else "test doubles")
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
                          limits=_run_limits(opts))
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


def _skill_rows(include_testing: bool) -> list[dict[str, Any]]:
    from planexec.skills.base import registry

    rows = []
    for name in registry.names(testing=include_testing):
        cls = registry.get(name)
        args = []
        for field, info in cls.Args.model_fields.items():
            ann = getattr(info.annotation, "__name__", str(info.annotation))
            args.append(f"{field}: {ann}" if info.is_required() else f"{field}?")
        rows.append({"name": name, "args": args, "guards": list(cls.guards),
                     "idempotent": cls.idempotent,
                     "failure_codes": [c.code for c in cls.failure_codes],
                     "result": cls.Result.__name__ if cls.Result else None,
                     "doc": (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else ""})
    return rows


def cmd_skills(opts: argparse.Namespace) -> int:
    rows = _skill_rows(opts.all)
    if opts.json:
        print(json.dumps(rows, indent=1))
        return EXIT_OK
    if not rows:
        print("no skills registered (the real skills come with the skills issue; "
              "--all shows the test doubles)")
        return EXIT_OK
    table = [("NAME", "ARGUMENTS", "GUARDS", "IDEMPOTENT", "FAILURE CODES")]
    for r in rows:
        table.append((r["name"], ", ".join(r["args"]) or "-", ",".join(r["guards"]) or "-",
                      "yes" if r["idempotent"] else "no",
                      ", ".join(r["failure_codes"]) or "-"))
    widths = [max(len(row[i]) for row in table) for i in range(len(table[0]) - 1)]
    for row in table:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False)) + "  " + row[-1])
    return EXIT_OK


def cmd_schema(opts: argparse.Namespace) -> int:
    from planexec.plan import plan_json_schema

    print(json.dumps(plan_json_schema(), indent=2))
    return EXIT_OK


def cmd_graph(opts: argparse.Namespace) -> int:
    from planexec.plan import plan_to_mermaid

    print(plan_to_mermaid(_load(opts.plan, opts)))
    return EXIT_OK


def cmd_explain(opts: argparse.Namespace) -> int:
    from planexec.exec.explain import explain
    from planexec.exec.trace import load_trace

    trace = load_trace(opts.trace)
    try:
        text = explain(trace.records, cut=trace.cut)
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
            "schema": cmd_schema, "graph": cmd_graph, "explain": cmd_explain,
            "view": view_cli.cmd_view, "export": view_cli.cmd_export,
            "campaign": cmd_campaign}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``planexec`` console script; returns the exit code."""
    opts = build_parser().parse_args(argv)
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

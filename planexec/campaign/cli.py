"""``planexec campaign ...``: run, resume, report, compare, schema.

Kept apart from planexec/cli.py, which only adds the subcommand; importing this module
costs nothing (everything heavy is imported by the command that needs it).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from planexec.errors import CampaignError

EXIT_OK = 0


def add_parser(sub: Any) -> None:
    """Add ``campaign`` and its subcommands to the ``planexec`` parser."""
    c = sub.add_parser("campaign", help="run many seeded, judged trials; report on them",
                       description="Campaigns: many seeded trials of plans over scenes or "
                                   "scene families and fault sets, judged (a)-(e), kept in "
                                   "a results folder (docs/campaigns.md).")
    csub = c.add_subparsers(dest="campaign_command", required=True, metavar="COMMAND")

    r = csub.add_parser("run", help="run a campaign file, or one plan N times (short form)")
    r.add_argument("target", metavar="FILE|PLAN",
                   help="a campaign file, or a plan (a file or a bundled plan's name) for "
                        "the short form")
    r.add_argument("--out", metavar="DIR",
                   help="the results folder (default: a new folder under ./campaigns/)")
    where = r.add_mutually_exclusive_group()
    where.add_argument("--scene", metavar="FILE", help="short form: run on this scene file")
    where.add_argument("--family", metavar="NAME",
                       help="short form: draw each trial's scene from this scene family "
                            "(default: the family 'default')")
    r.add_argument("--faults", metavar="FILE", help="short form: a fault file")
    r.add_argument("-p", dest="params", action="append", default=[], metavar="NAME=VALUE",
                   help="short form: a plan parameter (repeatable)")
    r.add_argument("--trials", type=int, metavar="N", help="short form: how many trials")
    r.add_argument("--seed", type=int, default=0, metavar="S",
                   help="short form: the first trial's seed (default 0)")
    r.add_argument("--timeout", type=float, metavar="SECONDS",
                   help="short form: stop a trial after this many seconds (default 600)")
    _engine_flags(r)

    s = csub.add_parser("resume", help="run the trials a stopped campaign is missing")
    s.add_argument("folder", metavar="DIR")
    s.add_argument("--retry", action="store_true",
                   help="also run again the trials that crashed or timed out")
    _engine_flags(s)

    p = csub.add_parser("report", help="write DIR/report.html and print the summary table")
    p.add_argument("folder", metavar="DIR")
    p.add_argument("--json", action="store_true", help="print the figures as JSON instead")
    p.add_argument("--record", action="store_true",
                   help="re-run the (e) and (c) trials recording their measurement frames")

    m = csub.add_parser("compare", help="what changed between two campaigns")
    m.add_argument("a", metavar="DIR_A")
    m.add_argument("b", metavar="DIR_B")
    m.add_argument("--json", action="store_true", help="print JSON instead of a table")

    csub.add_parser("schema", help="print the JSON Schema of campaign files")


def _engine_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=_workers, metavar="N",
                   help="trials at a time (default: the campaign's, else the cores)")
    p.add_argument("--engine", choices=("local", "ray"),
                   help="local: processes on this machine (default); ray: a Ray cluster")
    p.add_argument("--address", metavar="ADDR", help="the Ray cluster (default: a local Ray)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress, only the summary")


def _is_campaign_file(target: str) -> bool:
    """A campaign file is a YAML mapping with ``plans``; anything else is a plan."""
    import re

    from planexec.yamlio import load_yaml

    p = Path(target)
    if not p.is_file():
        return False
    try:
        data, _ = load_yaml(p, error_cls=CampaignError)
    except CampaignError:  # broken YAML: the loader it looks meant for reports it, located
        return re.search(r"^plans\s*:", p.read_text(errors="replace"), re.M) is not None
    return isinstance(data, dict) and "plans" in data


def short_form(opts: argparse.Namespace) -> Any:
    """The campaign the short form's flags describe (validated like a file)."""
    from planexec.campaign.spec import campaign_from_data
    from planexec.plan.params import parse_overrides
    from planexec.yamlio import Marks

    if opts.trials is None:
        raise CampaignError("the short form (a plan, not a campaign file) needs --trials N")
    data: dict[str, Any] = {
        "campaign": Path(opts.target).stem or "campaign",
        "plans": [{"plan": opts.target, "params": parse_overrides(opts.params)}],
        "scenes": [{"file": opts.scene} if opts.scene else {"family": opts.family or
                                                              "default"}],
        "faults": [{"file": opts.faults} if opts.faults else None],
        "seeds": {"count": opts.trials, "base": opts.seed},
    }
    if opts.timeout is not None:
        data["timeout"] = opts.timeout
    return campaign_from_data(data, Marks("<command line>"), Path.cwd(),
                              default_name=data["campaign"])


def cmd_run(opts: argparse.Namespace) -> int:
    from planexec.campaign.runner import run_campaign
    from planexec.campaign.spec import load_campaign

    if _is_campaign_file(opts.target):
        given = [f for f, v in (("--scene", opts.scene), ("--family", opts.family),
                                ("--faults", opts.faults), ("-p", opts.params),
                                ("--trials", opts.trials), ("--timeout", opts.timeout)) if v]
        if given:
            raise CampaignError(f"{', '.join(given)} are for the short form (a plan); the "
                                "campaign file says them itself", file=opts.target)
        loaded = load_campaign(opts.target)
    else:
        loaded = short_form(opts)
    result = run_campaign(loaded, out=opts.out, workers=opts.workers, engine=opts.engine,
                          address=opts.address, quiet=opts.quiet)
    _done(result)
    return EXIT_OK


def cmd_resume(opts: argparse.Namespace) -> int:
    from planexec.campaign.runner import resume_campaign

    result = resume_campaign(opts.folder, workers=opts.workers, engine=opts.engine,
                             address=opts.address, retry=opts.retry, quiet=opts.quiet)
    _done(result)
    return EXIT_OK


def _done(result: Any) -> None:
    tally = ", ".join(f"({k}) {v}" if len(k) == 1 and k != "-" else f"{k} {v}"
                      for k, v in result.counts.items() if v)
    print(f"{result.campaign_id}: {result.ran} trials run, {sum(result.counts.values())} of "
          f"{result.total} finished: {tally or 'none'}")
    print(f"  results in {result.folder}; planexec campaign report {result.folder} "
          "summarises them")


def cmd_report(opts: argparse.Namespace) -> int:
    from planexec.campaign import figures, report

    folder = Path(opts.folder)
    _check_folder(folder)
    if opts.json:
        print(json.dumps(figures.summary(folder), indent=1))
        return EXIT_OK
    path = report.write_report(folder, record=opts.record)
    print("\n".join(report.summary_lines(figures.summary(folder))))
    print(f"  report: {path}")
    return EXIT_OK


def cmd_compare(opts: argparse.Namespace) -> int:
    from planexec.campaign import compare

    for f in (opts.a, opts.b):
        _check_folder(Path(f))
    result = compare.compare(Path(opts.a), Path(opts.b))
    if opts.json:
        print(json.dumps(result, indent=1))
    else:
        print("\n".join(compare.compare_lines(result)))
    return EXIT_OK


def _check_folder(folder: Path) -> None:
    from planexec.campaign.store import Store

    Store.open(folder).close()  # "no campaign results here", located, when it is not one


def cmd_schema(opts: argparse.Namespace) -> int:
    from planexec.campaign.spec import campaign_schema

    print(json.dumps(campaign_schema(), indent=2))
    return EXIT_OK


def _workers(value: str) -> int:
    n = int(value)
    if n < 1:
        raise argparse.ArgumentTypeError("at least 1")
    return n


COMMANDS = {"run": cmd_run, "resume": cmd_resume, "report": cmd_report,
            "compare": cmd_compare, "schema": cmd_schema}


def command(opts: argparse.Namespace) -> int:
    """Run ``planexec campaign COMMAND``."""
    try:
        return COMMANDS[opts.campaign_command](opts)
    except KeyboardInterrupt:
        print("planexec: interrupted; the finished trials are kept", file=sys.stderr)
        return 1


__all__ = ["add_parser", "command", "short_form"]

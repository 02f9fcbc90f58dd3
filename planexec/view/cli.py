"""The viewers' part of the ``planexec`` command: ``view``, ``export`` and the ``run``
flags ``--html``, ``--serve``, ``--mcap`` and ``--frames`` (planexec/cli.py only wires
these in)."""

from __future__ import annotations

import argparse
import logging
import sys
import time
from typing import Any

from planexec.errors import InputError, MissingComponentError

log = logging.getLogger(__name__)

DEFAULT_PORT = 8765


def add_run_flags(r: argparse.ArgumentParser) -> None:
    """``run``'s viewer flags."""
    r.add_argument("--html", metavar="FILE",
                   help="write the replay page (one self-contained HTML file) here")
    r.add_argument("--serve", metavar="PORT", nargs="?", type=int, const=DEFAULT_PORT,
                   help="watch the run live in a browser at http://127.0.0.1:PORT/ "
                        f"(default {DEFAULT_PORT}; 0: any free port)")
    r.add_argument("--mcap", metavar="FILE",
                   help="write the run as an MCAP log for Foxglove or Rerun "
                        "(needs planexec[viz])")
    r.add_argument("--frames", action="store_true",
                   help="put the camera frames and window pixels in the --trace file "
                        "(--html, --serve, --mcap and --record put them there too)")


def add_commands(sub: Any) -> None:
    """The ``view`` and ``export`` subcommands."""
    v = sub.add_parser("view", help="the replay page of a trace (or one window's picture)")
    v.add_argument("trace", metavar="TRACE")
    v.add_argument("-o", "--output", metavar="FILE",
                   help="where to write it (default: TRACE with .html, or -window-N.png)")
    v.add_argument("--plan", metavar="FILE",
                   help="the plan file for the tree (default: the one the trace names)")
    v.add_argument("--window", metavar="N", type=int,
                   help="draw window read N as the corner-finder saw it (thesis fig. 25)")
    x = sub.add_parser("export", help="convert a trace for other tools")
    x.add_argument("trace", metavar="TRACE")
    x.add_argument("--mcap", metavar="FILE", required=True,
                   help="write an MCAP log (Foxglove, Rerun; needs planexec[viz])")


def _default_output(trace: str, suffix: str) -> str:
    from pathlib import Path

    p = Path(trace)
    return str(p.with_name(p.stem + suffix))


def cmd_view(opts: argparse.Namespace) -> int:
    if opts.window is not None:
        from planexec.view.window_picture import write_window_picture

        out = opts.output or _default_output(opts.trace, f"-window-{opts.window}.png")
        write_window_picture(opts.trace, opts.window, out)
        print(f"window read {opts.window} drawn in {out}")
        return 0
    from planexec.view.page import write_trace_page

    out = opts.output or _default_output(opts.trace, ".html")
    write_trace_page(opts.trace, out, opts.plan, opts.plans)
    print(f"replay page written to {out} (open it in a browser)")
    return 0


def cmd_export(opts: argparse.Namespace) -> int:
    from planexec.view.mcap_log import export_trace

    counts = export_trace(opts.trace, opts.mcap)
    print(f"MCAP written to {opts.mcap}: {sum(counts.values())} messages on "
          f"{sum(1 for c in counts.values() if c)} topics")
    return 0


class RunViews:
    """What ``run``'s viewer flags add to a run: the sinks and the harness observer it
    gets, the live server, and the files written after it."""

    def __init__(self, opts: argparse.Namespace, plan: Any, rig: Any) -> None:
        self.opts = opts
        self.plan = plan
        self.live: Any = None
        self.memory: Any = None
        self.sinks: list[Any] = []
        self.watchers: list[Any] = []
        html, serve, mcap = opts.html, opts.serve, opts.mcap
        if mcap:
            from planexec.view.mcap_log import _writer_module

            _writer_module()  # say a missing extra before the run, not after it
        if serve is not None and not 0 <= serve <= 65535:
            raise InputError(f"--serve {serve}: a port is 0-65535")
        wanted = any((opts.trace, html, serve is not None, mcap, opts.record))
        if wanted:
            from planexec.trial import goal_of
            from planexec.view.observe import RunObserver

            frames = bool(html or serve is not None or mcap or opts.frames or opts.record)
            self.watchers.append(RunObserver(rig.world, rig.simulator, goal=goal_of(plan),
                                             frames=frames))
        if html or mcap:
            from planexec.exec import MemorySink

            self.memory = MemorySink()
            self.sinks.append(self.memory)
        if serve is not None:
            from planexec.view.live import LiveView

            self.live = LiveView(plan, port=serve)
            try:
                url = self.live.start()
            except OSError as exc:
                raise MissingComponentError(f"--serve {serve}: cannot listen on "
                                            f"127.0.0.1:{serve} ({exc.strerror})") from None
            print(f"live view: {url}", file=sys.stderr, flush=True)
            self.sinks.append(self.live)

    def finish(self) -> list[str]:
        """Write the page and the log; the lines to tell the user."""
        lines = []
        if self.memory is not None:
            records = self.memory.records
            if self.opts.html:
                from planexec.view.page import write_page

                write_page(self.opts.html, records, self.plan)
                lines.append(f"  replay page: {self.opts.html}")
            if self.opts.mcap:
                from planexec.view.mcap_log import write_mcap

                write_mcap(self.opts.mcap, records)
                lines.append(f"  MCAP log: {self.opts.mcap}")
        if self.live is not None:
            lines.append(f"  live view: {self.live.url} (the finished run)")
        return lines

    def linger(self) -> None:
        """With ``--serve`` at a terminal, keep serving the finished run until Ctrl-C;
        otherwise stop at once (the page already open keeps what it received)."""
        if self.live is None:
            return
        try:
            if sys.stdin is not None and sys.stdin.isatty() and sys.stdout.isatty():
                print("  serving until Ctrl-C", file=sys.stderr, flush=True)
                while True:
                    time.sleep(3600)
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def stop(self) -> None:
        if self.live is not None:
            self.live.stop()
            self.live = None


__all__ = ["RunViews", "add_commands", "add_run_flags", "cmd_export", "cmd_view"]

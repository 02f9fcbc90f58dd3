"""The live view's server without a browser: the run never waits for a client, a client
too slow is dropped and picks up again from where it was, a client gone changes nothing,
and ``run --serve`` says where to look (test doubles: fast)."""

from __future__ import annotations

import http.client
import json
import socket
import threading
from pathlib import Path

import pytest
from view_support import run_cli

from planexec.exec import MemorySink
from planexec.plan import load_plan
from planexec.view import live as live_mod
from planexec.view.live import LiveView

GOOD = Path(__file__).resolve().parent / "plans" / "good" / "grasp_like.yaml"


def _run(*sinks):
    """GRASP_LIKE on the test doubles with ``sinks``; the records as a file reader sees them."""
    from planexec.exec.hardware import Rig
    from planexec.skills.testing import fake_hardware
    from planexec.trial import run_judged
    from planexec.view.observe import RunObserver
    from planexec.world import WorldModel

    rig = Rig(fake_hardware(), WorldModel.empty())
    memory = MemorySink()
    run_judged(load_plan(GOOD), rig, sinks=[*sinks, memory],
               watchers=[RunObserver(rig.world)])
    return memory.records


def _events(port: int, last_id: int | None = None, path: str = "/events") -> list[dict]:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    conn.request("GET", path, headers={} if last_id is None else {"Last-Event-ID": str(last_id)})
    body = conn.getresponse().read().decode()
    conn.close()
    return [json.loads(line[6:]) for line in body.splitlines() if line.startswith("data: {")]


def test_a_stalled_client_is_dropped_never_waited_for_and_catches_up(monkeypatch):
    monkeypatch.setattr(live_mod, "QUEUE_SIZE", 4)
    view = LiveView(load_plan(GOOD))
    view.start()
    try:
        _, stalled = view.subscribe(0)  # a client whose handler reads nothing
        records = _run(view)  # the run finishes, however far behind the client is
        assert stalled is not None and stalled.dropped
        assert len(view.lines) == len(records) > 4
        # its browser reconnects with the last id it had: it gets the rest, then the end
        rest = _events(view.port, last_id=2)
        assert [r["seq"] for r in rest] == [r["seq"] for r in records[3:]]
        page = http.client.HTTPConnection("127.0.0.1", view.port, timeout=30)
        page.request("GET", "/")
        html = page.getresponse().read().decode()
        page.close()
        assert '"live":false' in html and "GRASP_LIKE" in html  # the finished run's page
    finally:
        view.stop()


class _Hold:
    """Holds the run at its 5th record until a client has gone away."""

    def __init__(self) -> None:
        self.go = threading.Event()

    def write(self, record):
        if record["seq"] == 5:
            self.go.wait(30)

    def close(self):
        pass


def test_a_browser_closed_mid_run_changes_nothing():
    plain = _run()
    view = LiveView(load_plan(GOOD))
    view.start()
    hold = _Hold()
    out = {}
    thread = threading.Thread(target=lambda: out.setdefault("records", _run(view, hold)))
    try:
        sock = socket.create_connection(("127.0.0.1", view.port), timeout=30)
        sock.sendall(b"GET /events?from=0 HTTP/1.1\r\nHost: x\r\n\r\n")
        thread.start()
        got = b""
        while got.count(b"\ndata: ") < 5:
            got += sock.recv(65536)
        sock.close()  # the browser tab closed
        hold.go.set()
        thread.join(60)
        assert out["records"] == plain  # the same trace as a run nobody watched
    finally:
        hold.go.set()
        view.stop()


def test_run_serve_says_where_and_stops_with_the_run_when_nobody_is_at_a_terminal():
    code, out, err = run_cli("run", str(GOOD), "--hardware", "none", "-q", "--serve", "0")
    assert code == 0
    assert "live view: http://127.0.0.1:" in err


def test_run_serve_on_a_port_in_use_is_one_line(tmp_path):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        code, out, err = run_cli("run", str(GOOD), "--hardware", "none", "-q", "--serve",
                                 str(port))
    assert code == 2 and err.count("\n") == 1 and f"--serve {port}" in err


@pytest.mark.parametrize("port", ["70000", "-1"])
def test_run_serve_refuses_a_port_out_of_range(port):
    code, out, err = run_cli("run", str(GOOD), "--hardware", "none", "--serve", port)
    assert code == 2 and "0-65535" in err

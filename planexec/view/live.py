"""``planexec run ... --serve [PORT]``: the replay page served on 127.0.0.1 while the run
goes on, fed with the trace's records as they happen (server-sent events).

The standard library's ``http.server`` in a daemon thread is enough for one person
watching (no dependency to keep). The run never waits for a browser: :class:`LiveView`
is a trace sink whose ``write`` appends the record to the history and hands it to each
connected client's bounded queue without blocking; a client that falls behind by a
whole queue is dropped (its browser reconnects and is sent the history it missed, from
the ``Last-Event-ID`` it had), and a browser closed changes nothing.
"""

from __future__ import annotations

import json
import logging
import queue
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any
from urllib.parse import parse_qs, urlparse

log = logging.getLogger(__name__)

QUEUE_SIZE = 4096
"""Records a client may fall behind before it is dropped."""
KEEPALIVE_S = 5.0
"""A comment line this often keeps an idle stream open (and finds closed browsers)."""
_END = None
"""Put in a client's queue: the stream is over."""


class _Client:
    def __init__(self) -> None:
        self.queue: queue.Queue[str | None] = queue.Queue(QUEUE_SIZE)
        self.dropped = False


class LiveView:
    """A trace sink that serves the page and streams the records (see the module doc).

    ``plan`` (the loaded plan) gives the page its tree. :meth:`start` binds the port
    (0: any free one) and returns the URL.
    """

    def __init__(self, plan: Any = None, port: int = 0, host: str = "127.0.0.1") -> None:
        self.plan = plan
        self.host = host
        self.port = port
        self.lines: list[str] = []
        """Every record so far, as its JSON line (what a reconnecting client replays)."""
        self._lock = threading.Lock()
        self._clients: list[_Client] = []
        self._server: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None
        self.finished = False
        self.served = 0
        """Clients that connected to the stream."""

    # ------------------------------------------------------------- the sink

    def write(self, record: dict[str, Any]) -> None:
        from planexec.exec.trace import _encode

        line = _encode(record)
        with self._lock:
            self.lines.append(line)
            for c in self._clients:
                if c.dropped:
                    continue
                try:
                    c.queue.put_nowait(line)
                except queue.Full:  # too slow: dropped, never waited for
                    c.dropped = True
                    log.info("live view: a client fell %d records behind; dropped", QUEUE_SIZE)

    def close(self) -> None:
        """The run is over: every stream ends after the records it has (the server
        keeps serving the finished page until :meth:`stop`)."""
        with self._lock:
            self.finished = True
            for c in self._clients:
                self._end(c)

    @staticmethod
    def _end(c: _Client) -> None:
        try:
            c.queue.put_nowait(_END)
        except queue.Full:
            c.dropped = True

    # ------------------------------------------------------------- serving

    def start(self) -> str:
        """Serve in a daemon thread; returns the page's URL."""
        view = self

        class Handler(_Handler):
            live = view

        self._server = ThreadingHTTPServer((self.host, self.port), Handler)
        self._server.daemon_threads = True
        self.port = self._server.server_address[1]
        self._thread = threading.Thread(target=self._server.serve_forever,
                                        name="planexec-live", daemon=True)
        self._thread.start()
        return self.url

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    def stop(self) -> None:
        """Stop serving (streams still open end)."""
        self.close()
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None

    def page(self) -> str:
        from planexec.view.page import render_page
        from planexec.view.replay import page_data

        with self._lock:
            records = [json.loads(line) for line in self.lines]
        return render_page(page_data(records, self.plan, live=not self.finished))

    def subscribe(self, start: int) -> tuple[list[str], _Client | None]:
        """The history from record ``start`` on and a client queue for what follows
        (None when the run is over: the history is all there is)."""
        with self._lock:
            backlog = self.lines[max(0, start):]
            if self.finished:
                return backlog, None
            client = _Client()
            self._clients.append(client)
            self.served += 1
            return backlog, client

    def unsubscribe(self, client: _Client) -> None:
        with self._lock:
            if client in self._clients:
                self._clients.remove(client)


class _Handler(BaseHTTPRequestHandler):
    live: LiveView
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - the base's name
        log.debug("live view: " + format, *args)

    def do_GET(self) -> None:  # noqa: N802 - http.server's name
        url = urlparse(self.path)
        if url.path in ("/", "/index.html"):
            self._send(200, "text/html; charset=utf-8", self.live.page().encode("utf-8"))
        elif url.path == "/events":
            self._events(url.query)
        elif url.path == "/records.jsonl":
            with self.live._lock:
                body = "".join(line + "\n" for line in self.live.lines)
            self._send(200, "application/x-ndjson; charset=utf-8", body.encode("utf-8"))
        elif url.path == "/favicon.ico":  # the browser asks; there is none
            self.send_response(204)
            self.send_header("Content-Length", "0")
            self.end_headers()
        else:
            self._send(404, "text/plain; charset=utf-8", b"not found\n")

    def _send(self, code: int, kind: str, body: bytes) -> None:
        self.send_response(code)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _events(self, query: str) -> None:
        start = 0
        last = self.headers.get("Last-Event-ID")
        try:
            if last is not None:
                start = int(last) + 1
            else:
                start = int(parse_qs(query).get("from", ["0"])[0])
        except ValueError:
            start = 0
        backlog, client = self.live.subscribe(start)
        self.send_response(200)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        n = start
        try:
            for line in backlog:
                n = self._event(line, n)
            while client is not None and not client.dropped:
                try:
                    item = client.queue.get(timeout=KEEPALIVE_S)
                except queue.Empty:
                    self.wfile.write(b": keep-alive\n\n")
                    self.wfile.flush()
                    continue
                if item is None:  # _END: the run is over
                    break
                n = self._event(item, n)
            if client is None or not client.dropped:  # the run is over: say so, no retry
                self.wfile.write(b"event: end\ndata: end\n\n")
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError, OSError):
            pass  # the browser went away: nothing else changes
        finally:
            if client is not None:
                self.live.unsubscribe(client)

    def _event(self, line: str, n: int) -> int:
        # the id is the record's index: a reconnect resumes after it
        self.wfile.write(f"id: {n}\ndata: {line}\n\n".encode())
        self.wfile.flush()
        return n + 1


__all__ = ["LiveView"]

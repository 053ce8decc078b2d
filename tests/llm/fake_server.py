"""A loopback stand-in for an OpenAI-compatible server: it plays a script of replies.

Each request to /v1/chat/completions takes the next reply from the script; when the script
runs out, the last reply repeats.  A reply is an HTTP status with a JSON body, raw bytes, or
a hang (the server holds the connection open until it is stopped)."""

from __future__ import annotations

import json
import socket
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


@dataclass(frozen=True)
class Reply:
    status: int = 200
    body: bytes = b""
    content_type: str = "application/json"
    headers: tuple[tuple[str, str], ...] = ()
    hang: bool = False


def chat(text: str | None, finish_reason: str = "stop", model: str = "fake-model") -> Reply:
    body = {
        "id": "chatcmpl-fake",
        "object": "chat.completion",
        "created": 0,
        "model": model,
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": text},
                "finish_reason": finish_reason,
            }
        ],
        "usage": {"prompt_tokens": 11, "completion_tokens": 7, "total_tokens": 18},
    }
    return Reply(body=json.dumps(body).encode())


def error(status: int, message: str = "boom", retry_after: str | None = None) -> Reply:
    headers = (("Retry-After", retry_after),) if retry_after is not None else ()
    body = json.dumps({"error": {"message": message, "type": "server_error"}}).encode()
    return Reply(status=status, body=body, headers=headers)


HANG = Reply(hang=True)


@dataclass
class FakeServer:
    script: list[Reply]
    requests: list[dict] = field(default_factory=list)  # path, headers (lower case), JSON body
    url: str = ""
    stopping: threading.Event = field(default_factory=threading.Event)

    def next_reply(self) -> Reply:
        n = len(self.requests) - 1
        return self.script[min(n, len(self.script) - 1)]


def _handler(fake: FakeServer) -> type[BaseHTTPRequestHandler]:
    class Handler(BaseHTTPRequestHandler):
        def do_POST(self) -> None:
            length = int(self.headers.get("Content-Length", 0))
            body = json.loads(self.rfile.read(length) or b"{}")
            headers = {k.lower(): v for k, v in self.headers.items()}
            fake.requests.append({"path": self.path, "headers": headers, "body": body})
            reply = fake.next_reply()
            if reply.hang:
                fake.stopping.wait(60)
                return
            self.send_response(reply.status)
            self.send_header("Content-Type", reply.content_type)
            self.send_header("Content-Length", str(len(reply.body)))
            for name, value in reply.headers:
                self.send_header(name, value)
            self.end_headers()
            self.wfile.write(reply.body)

        def log_message(self, *args: object) -> None:
            pass  # keep test output clean

    return Handler


@contextmanager
def fake_server(*script: Reply) -> Iterator[FakeServer]:
    """Serve the script on 127.0.0.1 at a free port; yield the server with its base URL."""
    fake = FakeServer(script=list(script))
    server = ThreadingHTTPServer(("127.0.0.1", 0), _handler(fake))
    server.daemon_threads = True
    fake.url = f"http://127.0.0.1:{server.server_address[1]}/v1"
    thread = threading.Thread(target=server.serve_forever, args=(0.02,), daemon=True)
    thread.start()
    try:
        yield fake
    finally:
        fake.stopping.set()
        server.shutdown()
        server.server_close()


def refused_url() -> str:
    """Return a loopback URL where nothing listens: connecting to it is refused."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    return f"http://127.0.0.1:{port}/v1"

"""A GGUF model run in process by xllamacpp, served on 127.0.0.1 and asked through the same
OpenAI client as any remote server, so the local and remote paths cannot drift apart."""

from __future__ import annotations

import atexit
import secrets
import threading
import time
from pathlib import Path
from typing import Any

from llmmap.llm.base import ChatRequest, Completion, ConstraintKind
from llmmap.llm.errors import LlmUnavailable
from llmmap.llm.openai_backend import DEFAULT_TIMEOUT_S, OpenAIChat

DEFAULT_THREADS = 1  # two threads on a busy 2-core machine fell to 0.5 tokens/s; one did not
DEFAULT_CONTEXT = 8192
LOAD_TIMEOUT_S = 120.0
_POLL_S = 0.1


class LocalServer:
    """Start and stop an xllamacpp server for one model file; `url` is its OpenAI base URL."""

    def __init__(
        self,
        path: str | Path,
        threads: int = DEFAULT_THREADS,
        context: int = DEFAULT_CONTEXT,
        load_timeout: float = LOAD_TIMEOUT_S,
    ) -> None:
        self.path = Path(path)
        self.threads = threads
        self.context = context
        self.load_timeout = load_timeout
        # A key of its own, so that no other local process can use the server; never written.
        self.api_key = secrets.token_urlsafe(16)
        self._server: Any = None
        self.url: str | None = None

    def start(self) -> str:
        """Load the model and wait until the server answers; return its base URL."""
        if self.url is not None:
            return self.url
        if not self.path.is_file():
            raise LlmUnavailable(f"model file not found: {self.path}")
        try:
            import xllamacpp
        except ImportError:
            raise LlmUnavailable(
                "the xllamacpp package is not installed: pip install 'llmmap[llm]'"
            ) from None
        params = xllamacpp.CommonParams()
        params.model.path = str(self.path)
        params.hostnames = ["127.0.0.1"]
        params.port = 0  # a free port, read back from listening_address
        params.api_keys = [self.api_key]
        params.n_ctx = self.context
        params.n_parallel = 1
        params.cpuparams.n_threads = self.threads
        params.cpuparams_batch.n_threads = self.threads
        params.verbosity = 0  # llama.cpp's own log would flood the terminal
        self._server = self._load(xllamacpp, params)
        address = self._server.listening_address
        self._wait_ready(address)
        self.url = address + "/v1"
        return self.url

    def _load(self, xllamacpp: Any, params: Any) -> Any:
        """Build the server in a thread, so that a model that never loads cannot hang us."""
        box: dict[str, Any] = {}

        def build() -> None:
            try:
                box["server"] = xllamacpp.Server(params)
            except Exception as e:  # anything the native loader raises
                box["error"] = e

        thread = threading.Thread(target=build, name="llmmap-xllamacpp-load", daemon=True)
        thread.start()
        thread.join(self.load_timeout)
        if thread.is_alive():
            raise LlmUnavailable(f"{self.path.name} did not load within {self.load_timeout:g} s")
        if "error" in box:
            raise LlmUnavailable(f"xllamacpp could not load {self.path}: {box['error']}")
        return box["server"]

    def _wait_ready(self, address: str) -> None:
        # Imported here: every `llmmap` command reaches this module, few start a server.
        import urllib.error
        import urllib.request

        deadline = time.monotonic() + self.load_timeout
        while True:
            try:
                with urllib.request.urlopen(f"{address}/health", timeout=1.0) as response:
                    if response.status == 200:
                        return
            except (urllib.error.URLError, OSError):
                pass  # not listening yet, or still loading (503)
            if time.monotonic() > deadline:
                self.stop()
                raise LlmUnavailable(f"the local server at {address} never became ready")
            time.sleep(_POLL_S)

    def stop(self) -> None:
        # Dropping the last reference runs the native destructor, which joins the server.
        self._server = None
        self.url = None

    def __enter__(self) -> LocalServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


_SHARED: dict[tuple[Path, int, int], LocalServer] = {}
_SHARED_LOCK = threading.Lock()


def shared_server(path: str | Path, threads: int, context: int) -> LocalServer:
    """Return the process's one server for this model file and settings, not yet started.

    A bench plans instance after instance in one worker process; loading the model once per
    process, not once per instance, saves its load time (seconds for a 7B model) each time.
    The servers stop when the process exits, or at stop_shared_servers()."""
    key = (Path(path).resolve(), threads, context)
    with _SHARED_LOCK:
        if key not in _SHARED:
            if not _SHARED:
                atexit.register(stop_shared_servers)
            _SHARED[key] = LocalServer(path, threads=threads, context=context)
        return _SHARED[key]


def stop_shared_servers() -> None:
    """Stop every shared server, freeing the models' memory."""
    with _SHARED_LOCK:
        servers = list(_SHARED.values())
        _SHARED.clear()
    for server in servers:
        server.stop()


class LocalModel:
    """The `local:PATH.gguf` backend: the process's shared LocalServer for the file, started on
    the first call and left running for the next model of the same file."""

    constraints = frozenset({ConstraintKind.GRAMMAR, ConstraintKind.JSON})

    def __init__(
        self,
        path: str | Path,
        threads: int = DEFAULT_THREADS,
        timeout: float = DEFAULT_TIMEOUT_S,
        context: int = DEFAULT_CONTEXT,
    ) -> None:
        self.server = shared_server(path, threads, context)
        self.name = f"local:{path}"
        self.timeout = timeout
        self._chat: OpenAIChat | None = None

    def complete(self, request: ChatRequest) -> Completion:
        if self._chat is None:
            self._chat = OpenAIChat(
                self.server.path.stem,
                base_url=self.server.start(),
                api_key=self.server.api_key,
                timeout=self.timeout,
                constraints=self.constraints,
                name=self.name,
            )
        # The server names the model by its full path; the file name says as much, portably.
        return self._chat.complete(request).model_copy(update={"model": self.server.path.name})

    def close(self) -> None:
        """Close the client; the shared server keeps the model loaded for the next one."""
        if self._chat is not None:
            self._chat.close()
            self._chat = None

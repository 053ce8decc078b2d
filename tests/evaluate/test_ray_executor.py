"""`bench --executor ray` against a real Ray cluster, started by `ray start --head` here.

The cluster runs with token authentication, as Ray 2.61 does by default, and is stopped after
the module even when a test fails: its processes are one process group, ended by its id."""

import contextlib
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

import llmmap
from llmmap.cli import main
from llmmap.evaluate.store import RESULTS, read_records

ray = pytest.importorskip("ray")

ROOT = Path(llmmap.__file__).parent.parent  # the checkout under test
START_TIMEOUT_S = 90  # a head on a busy 2-core machine
STOP_TIMEOUT_S = 20
RUN_TIMEOUT_S = 180  # any command of a test: a broken cluster must fail it, never hang it
BENCH = ["bench", "--families", "servewater,servefruit", "--runs", "2"]
# One worker under `pytest -n` runs this module, so the module's one cluster serves it all.
pytestmark = pytest.mark.xdist_group("ray")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    def __init__(self, root: Path) -> None:
        self.root = root
        self.home = root / "home"  # holds ~/.ray/auth_token, the token's default place
        # Ray's sockets live in here, and a socket's path has at most 107 bytes: keep it short.
        self.temp_dir = Path(tempfile.mkdtemp(prefix="ray-"))
        self.port = free_port()
        self.address = f"127.0.0.1:{self.port}"

    def env(self, home: Path | None = None, **extra: str) -> dict[str, str]:
        """What a process on this machine sees: no token unless its home holds one; the
        auth mode set, so the test means the same on a Ray whose default differs."""
        env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
        env.pop("PYTHONPATH", None)
        env.update(HOME=str(home or self.home), RAY_AUTH_MODE="token", **extra)
        # A head stopped by SIGTERM waits this long for work to drain first; there is none.
        env["RAY_GRACEFUL_SHUTDOWN_DRAIN_TIMEOUT_S"] = "0"
        return env

    def driver_env(self, home: Path | None = None, **extra: str) -> dict[str, str]:
        return self.env(home, PYTHONPATH=str(ROOT), **extra)


def run(command: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    return subprocess.run(
        command, cwd=cwd, env=env, capture_output=True, text=True, timeout=RUN_TIMEOUT_S
    )


@pytest.fixture(scope="module")
def cluster(tmp_path_factory) -> Iterator[Cluster]:
    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable))
    if ray_cli is None:
        pytest.skip("the ray command is not installed beside this Python")
    cluster = Cluster(tmp_path_factory.mktemp("ray-cluster"))
    cluster.home.mkdir()
    token = run([ray_cli, "get-auth-token", "--generate"], cluster.root, cluster.env())
    assert token.returncode == 0, token.stderr
    log = (cluster.root / "ray-start.log").open("w")
    # Every port fixed by default gets a free one, so two such tests on one machine coexist.
    head = subprocess.Popen(
        [
            ray_cli, "start", "--head", "--block",
            "--node-ip-address", "127.0.0.1",
            "--port", str(cluster.port),
            "--ray-client-server-port", str(free_port()),
            "--dashboard-port", str(free_port()),
            "--dashboard-agent-listen-port", str(free_port()),
            "--include-dashboard", "false",
            "--num-cpus", "2",
            "--object-store-memory", str(100 * 1024 * 1024),
            "--disable-usage-stats",
            "--temp-dir", str(cluster.temp_dir),
        ],  # fmt: skip
        cwd=cluster.root,
        env=cluster.env(),
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,  # its own process group: stopped by its id, with all it starts
    )
    try:
        _wait_until_started(head, cluster.root / "ray-start.log")
        yield cluster
    finally:
        _stop(head)
        log.close()
        shutil.rmtree(cluster.temp_dir, ignore_errors=True)


def _wait_until_started(head: subprocess.Popen, log: Path) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while "Ray runtime started" not in log.read_text():
        if head.poll() is not None or time.monotonic() > deadline:
            pytest.fail(f"ray start --head did not start:\n{log.read_text()[-3000:]}")
        time.sleep(0.2)


def _stop(head: subprocess.Popen) -> None:
    # `ray stop` would end every Ray on this machine, not only this test's cluster.
    head.terminate()  # with --block, ray start then stops what it started
    with contextlib.suppress(subprocess.TimeoutExpired):
        head.wait(timeout=STOP_TIMEOUT_S)
    with contextlib.suppress(ProcessLookupError):
        os.killpg(head.pid, signal.SIGKILL)  # whatever is left of the group
    head.wait(timeout=STOP_TIMEOUT_S)


def error_line(stderr: str) -> str:
    """The CLI's one line; Ray's C++ core may print warnings before it."""
    assert "Traceback" not in stderr and stderr.count("llmmap: error:") == 1, stderr
    return stderr.strip().splitlines()[-1]


@pytest.mark.slow
def test_a_bench_on_the_cluster_records_what_a_local_run_records(cluster, tmp_path):
    assert main([*BENCH, "--out", str(tmp_path / "local")]) == 0
    local = {r.instance: r for r in read_records(tmp_path / "local")}
    # Run from outside the checkout: Ray puts the driver's working directory on the
    # workers' path, and the workers must find llmmap without it.
    out = tmp_path / "on-ray"
    driver = subprocess.Popen(
        [sys.executable, "-m", "llmmap.cli", *BENCH, "--executor", "ray", "-j", "2"]
        + ["--out", str(out)],
        cwd=tmp_path,
        env=cluster.driver_env(RAY_ADDRESS=cluster.address),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        stdout, stderr = driver.communicate(timeout=RUN_TIMEOUT_S)
    finally:
        driver.kill()
    assert driver.returncode == 0, stderr
    assert "8 instances run, 0 already in the store" in stdout
    on_ray = {r.instance: r for r in read_records(out)}
    assert on_ray.keys() == local.keys() and len(on_ray) == 8  # 2 methods x 2 families x 2
    verdict = ("success", "failure_kind", "steps", "actions", "makespan_optimal", "planner")
    for instance, record in on_ray.items():
        assert [getattr(record, f) for f in verdict] == [
            getattr(local[instance], f) for f in verdict
        ], instance
    workers = {r.worker.rsplit(":", 1)[1] for r in on_ray.values()}
    assert str(driver.pid) not in workers  # each instance ran in a Ray worker process


@pytest.mark.slow
def test_the_workers_import_the_drivers_llmmap(cluster, tmp_path):
    where = (
        "import importlib.resources as r; from llmmap.evaluate.executors import RayExecutor; "
        "print(*RayExecutor(1).map(r.files, ['llmmap']))"
    )
    found = run(
        [sys.executable, "-c", where],
        tmp_path,
        cluster.driver_env(RAY_ADDRESS=cluster.address),
    )
    assert found.returncode == 0, found.stderr
    shipped = Path(found.stdout.strip().splitlines()[-1])
    # The copy Ray unpacked from the driver's upload, not an llmmap installed on the node.
    assert cluster.temp_dir in shipped.parents
    assert (shipped / "evaluate/executors.py").read_bytes() == (
        ROOT / "llmmap/evaluate/executors.py"
    ).read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize(
    "token, message",
    [
        (None, "needs an authentication token and this machine has none"),
        ("0" * 64, "refused the authentication token in ~/.ray/auth_token"),
    ],
)
def test_a_driver_without_the_clusters_token_gets_one_line_saying_what_to_do(
    cluster, tmp_path, token, message
):
    home = tmp_path / "home"
    if token:
        (home / ".ray").mkdir(parents=True)
        (home / ".ray/auth_token").write_text(token)
    command = [sys.executable, "-m", "llmmap.cli", *BENCH, "--executor", "ray"]
    out = tmp_path / "store"
    command += ["--ray-address", cluster.address, "--out", str(out)]
    bench = run(command, tmp_path, cluster.driver_env(home=home))
    assert bench.returncode == 2
    line = error_line(bench.stderr)
    assert message in line and "`ray get-auth-token --generate`" in line, line
    assert not (out / RESULTS).exists()


def test_an_address_nobody_listens_on_is_one_line_at_once(tmp_path, capsys):
    address = f"127.0.0.1:{free_port()}"  # free: nobody listens there
    command = [*BENCH, "--executor", "ray", "--ray-address", address, "--out", str(tmp_path)]
    assert main(command) == 2
    line = error_line(capsys.readouterr().err)
    assert f"no Ray cluster at {address}" in line and "ray start --head" in line
    assert not (tmp_path / RESULTS).exists()


@pytest.mark.parametrize("address", ["head", "head:port", "ray://:10001"])
def test_an_address_that_is_no_host_and_port_is_one_line(tmp_path, capsys, address):
    command = [*BENCH, "--executor", "ray", "--ray-address", address, "--out", str(tmp_path)]
    assert main(command) == 2
    assert "is not HOST:PORT or ray://HOST:PORT" in error_line(capsys.readouterr().err)


@pytest.mark.slow
def test_an_address_that_answers_but_is_no_ray_head_times_out_in_one_line(tmp_path):
    with socket.socket() as listener:  # the kernel accepts; nothing ever answers
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        address = f"127.0.0.1:{listener.getsockname()[1]}"
        connect = (
            "from llmmap.errors import InputError; "
            "from llmmap.evaluate.executors import RayExecutor\n"
            f"try: RayExecutor(1, {address!r}, connect_timeout_s=3)\n"
            "except InputError as e: print(e)"
        )
        # With a token, as the driver needs one to get as far as connecting.
        env = {**os.environ, "PYTHONPATH": str(ROOT), "HOME": str(tmp_path)}
        env.update(RAY_AUTH_MODE="token", RAY_AUTH_TOKEN="0" * 64)
        tried = subprocess.run(
            [sys.executable, "-c", connect], env=env, capture_output=True, text=True, timeout=60
        )
    assert tried.returncode == 0, tried.stderr
    assert f"Ray cluster {address} accepted a connection but did not answer" in tried.stdout

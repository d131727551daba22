"""Shared fixtures: sketches checked against the bundled pure-Python toy robot."""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

from hsl.headless import ensure_headless_gl

# Before any test module imports MuJoCo, which picks its OpenGL backend when imported: on a
# machine without a display, a worker whose first file imported it with the default (GLFW)
# could not render later (the commands choose the same way in hsl.cli.main).
ensure_headless_gl()

from hsl.check import check_source  # noqa: E402
from hsl.robot import open_robot  # noqa: E402


def pytest_collection_modifyitems(items):
    """The files holding a test marked slow run first.  With the two workers of pytest-xdist
    (pyproject.toml: a file to a worker), starting the longest files first ends both workers
    at about the same time instead of leaving one to finish a long file alone."""
    slow = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: item.path not in slow)  # stable: the rest keep their order


@pytest.fixture
def toy():
    robot = open_robot("toy")
    yield robot
    robot.close()


REACH = Path(__file__).resolve().parents[1] / "programs" / "examples" / "reach.hsl"


@pytest.fixture(scope="session")
def record_reach():
    """record(folder, seeds): oracle demonstrations of the toy reach task, saved into folder as
    `hsl run --trace` saves them; returns folder."""
    from hsl.check import check_file
    from hsl.demos.record import save_episode
    from hsl.interp import run_episode

    def record(folder: Path, seeds) -> Path:
        program = check_file(REACH)
        robot = open_robot("toy")
        try:
            for seed in seeds:
                ep = run_episode(program, "reach", robot, seed=seed, teacher="oracle")
                assert ep.success
                save_episode(folder, program, ep, "oracle")
        finally:
            robot.close()
        return folder
    return record


@pytest.fixture
def sketch():
    """check_source with a `robot toy` header added."""
    def make(body: str, path: str = "t.hsl"):
        return check_source("robot toy\n" + body, path)
    return make



# ------------------------------------------------------------------- a user's own robot folder

PLANE_MANIFEST = """\
hsl_robot: 1
name: plane
adapter: plane.py:Plane
actions:
  Mark: {args: [{name: x, unit: m}], returns: [{name: x, unit: m}]}
tasks:
  draw: {max_steps: 100}
teachers: [oracle]
"""
# Its adapter has a bug (a mark beyond 1 m) and its teacher raises where it is told to.
PLANE_ADAPTER = """\
class Plane:
    def __init__(self, manifest, **options):
        self.manifest, self.sim_time = manifest, 0.0

    def reset(self, task, seed=None):
        self.marks = []

    def act(self, name, args):
        if args[0] > 1:
            return (self.marks[5],)  # raises: act
        self.marks.append(args[0])
        return args

    def success(self):
        return bool(self.marks)

    def teacher(self, kind, seed=None, error=0.0, fault=""):
        return Oracle(fault)

    def close(self):
        pass


class Oracle:
    def __init__(self, fault):
        self.fault = fault

    def body(self, skill):
        return {"Draw": self}[skill + self.fault.replace("step", "")]  # raises: body

    def start(self, args):
        return self

    def step(self, cnt, prev, ret):
        if self.fault == "step" and cnt == 1:
            return [][cnt]  # raises: step
        return ("Mark", (0.1,)) if cnt == 0 else (None, ())
"""


@pytest.fixture
def plane(tmp_path) -> Path:
    """A user's robot folder, tmp_path/plane: robot ``plane`` (one action, Mark), its adapter
    plane.py with a teacher 'oracle' whose option ``fault`` (body, step) makes it raise."""
    folder = tmp_path / "plane"
    folder.mkdir()
    (folder / "robot.yaml").write_text(PLANE_MANIFEST)
    (folder / "plane.py").write_text(PLANE_ADAPTER)
    return folder


@pytest.fixture
def plane_raises_at():
    """where -> the line of the plane robot's plane.py that raises there (act, body, step)."""
    lines = PLANE_ADAPTER.splitlines()
    return lambda where: next(i for i, text in enumerate(lines, 1)
                              if text.endswith(f"# raises: {where}"))


# ------------------------------------------------------------------- hsl installed from a wheel

REPO = Path(__file__).resolve().parents[1]
WHEEL_SOURCES = ("pyproject.toml", "setup.py", "README.md", "hsl", "robots", "programs")


@pytest.fixture(scope="session")
def installed_hsl(tmp_path_factory) -> Path:
    """The ``hsl`` command of a wheel built from this checkout, installed (not editable) into a
    fresh virtual environment.  Its dependencies are this environment's, reached through a .pth
    file, so nothing is downloaded; this checkout's own (editable) hsl stays out of sight.
    Built once per run: pytest-xdist's workers share the run's temporary folder, and the first
    worker to need it builds it while the others wait."""
    from filelock import FileLock
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # each worker's folder is inside the run's
    root = base / "wheel"
    with FileLock(f"{root}.lock"):
        if not (root / "done").is_file():
            shutil.rmtree(root, ignore_errors=True)  # what a failed build left
            _build_and_install(root)
            (root / "done").touch()
    return root / "venv" / "bin" / "hsl"


def _build_and_install(root: Path) -> None:
    src = root / "src"
    src.mkdir(parents=True)
    for name in WHEEL_SOURCES:  # a copy, so that building leaves no build/ in the checkout
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name,
                            ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(REPO / name, src / name)
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["wheel", "--no-deps", "--no-build-isolation", "-w", str(root / "dist"),
                          str(src)], check=True, capture_output=True)
    env = root / "venv"
    venv.create(env, with_pip=False)
    purelib = Path(sysconfig.get_path("purelib", vars={"base": env, "platbase": env}))
    (purelib / "_deps.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    wheel = next((root / "dist").glob("hsl-*.whl"))
    # --ignore-installed: the .pth makes this checkout's own hsl visible as installed
    subprocess.run(pip + ["--python", str(env / "bin" / "python"), "install", "--no-deps",
                          "--no-index", "--ignore-installed", str(wheel)],
                   check=True, capture_output=True)


def _hostile_steps(line: str) -> dict[str, str]:
    """The audit's hostile step lines, made from one good step line of a demonstration."""
    import json
    step = json.loads(line)
    mark = 0.123456789  # a placeholder replaced by number literals json.dumps cannot write

    def args(first) -> str:
        return json.dumps({**step, "args": [first] + step["args"][1:]})

    return {
        "integer 10**309 in args": args(10**309),
        "integer of 4301 digits": args(mark).replace(str(mark), "9" * 4301),
        "depth 1e400": json.dumps({**step, "depth": mark}).replace(str(mark), "1e400"),
        "cnt 10**4000": json.dumps({**step, "cnt": mark}).replace(str(mark), "1" + "0" * 4000),
        "args 1e308": args(1e308),
        "args NaN": args(mark).replace(str(mark), "NaN"),
        "args -Infinity": args(mark).replace(str(mark), "-Infinity"),
        "nested 100000 deep": args(mark).replace(str(mark), "[" * 100_000 + "]" * 100_000),
    }


@pytest.fixture(scope="session")
def hostile_steps():
    """name -> function(good step line) -> hostile step line (huge numbers, deep nesting)."""
    return lambda line: _hostile_steps(line)


# ------------------------------------------------------------------- a local Ray head (loopback)

def _port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def ray_head(tmp_path_factory):
    """A Ray head on loopback with token authentication, owned and stopped by the tests.

    One per test process: a Ray driver keeps the first token it read, so a second head (with
    its own token) could not be reached from the same process."""
    with pytest.MonkeyPatch.context() as monkeypatch:
        yield from _ray_head(tmp_path_factory.mktemp("ray"), monkeypatch)


def _ray_head(tmp_path, monkeypatch):
    import secrets
    import socket
    import time
    pytest.importorskip("ray")
    pytest.importorskip("grpc")  # Ray Client (ray://) needs ray[client]
    # `ray start` with this very interpreter: the workers it starts run it too, and so import
    # the hsl under test (a `ray` script elsewhere may belong to another Python)
    ray_cli = [sys.executable, "-m", "ray.scripts.scripts"]
    token = tmp_path / "token"
    token.write_text(secrets.token_hex(32))
    monkeypatch.setenv("RAY_AUTH_TOKEN_PATH", str(token))
    # Single-machine mode: Ray then resolves this node to 127.0.0.1, not a network address.
    monkeypatch.setenv("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "0")
    client = _port()
    temp = Path("/tmp") / f"hsl-ray-{secrets.token_hex(4)}"  # short: Ray's socket paths
    head = subprocess.Popen(
        [*ray_cli, "start", "--head", "--block", "--node-ip-address=127.0.0.1",
         f"--port={_port()}", f"--ray-client-server-port={client}", "--num-cpus=2",
         "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while True:
            if head.poll() is not None:
                pytest.fail(f"ray start exited with {head.returncode}")
            try:
                socket.create_connection(("127.0.0.1", client), 1).close()
                break
            except OSError:
                if time.monotonic() > deadline:
                    pytest.fail("the Ray head did not start within 180 s")
                time.sleep(0.5)
        yield f"ray://127.0.0.1:{client}"
    finally:
        head.terminate()
        try:
            head.wait(60)
        except subprocess.TimeoutExpired:
            os.killpg(head.pid, 9)
        shutil.rmtree(temp, ignore_errors=True)

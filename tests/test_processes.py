"""No process outlives the command: ``report`` and ``sweep`` killed at a few moments.

Each command runs as a subprocess carrying a marker in its environment, which
every process it starts inherits (forked or spawned), so the test finds them
all, also those that have been re-parented, by reading ``/proc/PID/environ``;
it also follows parent-pid chains from the command.  A signal goes to the main
process alone (as an IDE, a job manager or ``timeout`` sends it), or to its
whole process group (Ctrl-C in a terminal).  Then no process of the command
may remain.  The bounds below are generous limits for "hangs", not timings.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import textwrap
import threading
import time
import uuid
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.background import Background, report_progress
from fuzzytrack.controller.lifetime import (
    Terminated,
    interrupts_held,
    signals_as_exceptions,
)
from toml_text import sweep_spec

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="reads the process table in /proc"
)

MARKER = "FUZZYTRACK_PROCESS_TEST"
#: Longest wait for a moment to be reached (the command's workers to exist) [s].
REACH_S = 90.0
#: Longest wait for the command's processes to be gone after the signal [s]
#: (they must be gone at once; before the fix they lived on for 12 s or forever).
GONE_S = 2.0
#: The same for a sweep killed while its pool workers start: a spawned worker binds
#: itself to the main process (its pool initializer) only once its interpreter has
#: started and re-imported the command's script, which on a loaded 2-core machine has
#: taken more than 2 s; until then it cannot know that the main process has gone [s].
BOOTSTRAP_S = 8.0
#: Longest wait for the killed command's main process to exit [s].
EXIT_S = 30.0

SWEEP_SPEC = sweep_spec(
    3,
    {"nu_T_ratio": [0.2, 0.4, 0.6, 0.8], "noise": [0.0, 0.2, 0.4]},
    {"scenario": "circle", "starts": 4, "duration": 60.0},
    title="process test sweep",
)

#: A report whose first step waits in a worker for a worker of its own (which
#: writes a figure late and returns more than a pipe buffer holds), while the
#: second step fails.  ``mode`` says which fails: "main" (the second step's build)
#: or "worker" (the first step's worker, without collecting its own worker).
FAILING_REPORT = """
import sys, time
from pathlib import Path
import numpy as np
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.background import Background, report_progress
from fuzzytrack.reports.stability.assembly.document import Section
from fuzzytrack.reports.stability.assembly.builder import Step, collect, submit, write_report

mode, out, pids = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])

def late_figure(figures):
    with pids.open("a") as f:
        f.write("grandchild\\n")
    time.sleep(1.5)
    figures.mkdir(parents=True, exist_ok=True)
    (figures / "late.png").write_bytes(b"png")
    return np.zeros(1_000_000)

def middle(figures):
    inner = Background(late_figure, figures)
    if mode == "worker":
        while "grandchild" not in pids.read_text():
            time.sleep(0.05)
        raise RuntimeError("the worker's step failed")
    return inner.result().size

def prepare(ctx):
    pids.write_text("")
    submit(ctx, "middle", middle, ctx.figures)

def build_first(ctx):
    return Section("first", "first", "done"), {"n": collect(ctx, "middle")}

def build_failing(ctx):
    while "grandchild" not in pids.read_text():
        time.sleep(0.05)
    raise RuntimeError("the main process's step failed")

steps = [Step("first", "first", build_first, prepare)]
if mode == "main":
    steps.insert(0, Step("failing", "failing", build_failing))
write_report(default_config(), out, steps, quick=True)
"""


#: A parent that forks a child bound to it, writes the child's pid and ends at once.
#: ``watch`` as argument: without the kernel's help (the portable parent watch).
ORPHANING_PARENT = """
import os, sys, time
from fuzzytrack.controller import lifetime
if sys.argv[1] == "watch":
    lifetime._kernel_kills_orphan = lambda: False
parent = os.getpid()
child = os.fork()
if child == 0:
    lifetime.bind_to_parent(parent)
    time.sleep(60)
    os._exit(0)
with open(sys.argv[2], "w") as f:
    f.write(str(child))
time.sleep(0.5)  # the child is bound by now
os._exit(0)
"""


def _stat(pid: int) -> tuple[str, int] | None:
    """``(state, ppid)`` of ``pid``, or None when it is gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()
    return fields[0], int(fields[1])


def _pids() -> list[int]:
    return [int(p.name) for p in Path("/proc").iterdir() if p.name.isdigit()]


class Command:
    """A command run as a subprocess, with every process it starts.

    Parameters
    ----------
    argv : list of str
        The command line.
    cwd : Path
        Its working folder.
    """

    def __init__(self, argv: list[str], cwd: Path) -> None:
        self.token = uuid.uuid4().hex
        env = os.environ | {MARKER: self.token, "PYTHONUNBUFFERED": "1"}
        self.stderr_path = cwd / f"stderr-{self.token}.txt"
        with self.stderr_path.open("wb") as stderr:
            self.proc = subprocess.Popen(
                argv,
                cwd=cwd,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=stderr,
                start_new_session=True,  # its own group, as a shell job has
            )
        self.seen: set[int] = set()

    def alive(self) -> dict[int, int]:
        """The command's running processes (not the main one) by pid, with their ppid."""
        stats = {pid: s for pid in _pids() if (s := _stat(pid)) is not None}
        found = {pid for pid in stats if self._marked(pid)}
        frontier = [self.proc.pid]
        while frontier:
            parent = frontier.pop()
            children = [pid for pid, (_, ppid) in stats.items() if ppid == parent]
            found.update(children)
            frontier.extend(children)
        found.discard(self.proc.pid)
        found |= {pid for pid in self.seen if pid in stats}
        alive = {pid: stats[pid][1] for pid in found if stats[pid][0] not in "ZX"}
        self.seen |= set(alive)
        return alive

    def _marked(self, pid: int) -> bool:
        try:
            environ = Path(f"/proc/{pid}/environ").read_bytes()
        except OSError:
            return False
        return f"{MARKER}={self.token}".encode() in environ.split(b"\0")

    def wait_for(self, reached: Callable[[dict[int, int]], bool], what: str) -> None:
        """Poll until ``reached(alive())`` (fails if the command ends first or takes too long)."""
        deadline = time.monotonic() + REACH_S
        while not reached(self.alive()):
            assert self.proc.poll() is None, f"the command ended before {what}:\n{self.stderr()}"
            assert time.monotonic() < deadline, f"not reached in {REACH_S} s: {what}"
            time.sleep(0.05)

    def stderr(self) -> str:
        return self.stderr_path.read_text(errors="replace")

    def remaining(self, bound: float = GONE_S) -> dict[int, str]:
        """Waits up to ``bound`` seconds for the command's processes to end; the rest, by pid."""
        deadline = time.monotonic() + bound
        while (alive := self.alive()) and time.monotonic() < deadline:
            time.sleep(0.05)
        return {pid: _cmdline(pid) for pid in alive}

    def reap(self) -> int:
        """The main process's exit status (negative: the signal that ended it)."""
        try:
            return self.proc.wait(EXIT_S)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise

    def clean_up(self) -> None:
        """Kills whatever is left (so a failing test does not leave processes either)."""
        for pid in [self.proc.pid, *self.alive()]:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        self.proc.wait()


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:120]
    except OSError:
        return "?"


@pytest.fixture
def run(tmp_path):
    """``run(argv)`` starts a command; every command started is cleaned up afterwards."""
    started: list[Command] = []

    def start(argv: list[str]) -> Command:
        started.append(Command(argv, tmp_path))
        return started[-1]

    yield start
    for command in started:
        command.clean_up()


def _fuzzytrack(*args: str) -> list[str]:
    return [sys.executable, "-m", "fuzzytrack", *args]


def _workers(alive: dict[int, int]) -> bool:
    """The report's forked workers exist (at least two)."""
    return len(alive) >= 2


def _grandchild(main: int) -> Callable[[dict[int, int]], bool]:
    """A worker started by a worker exists."""
    return lambda alive: any(ppid in alive for ppid in alive.values())


def _pool(alive: dict[int, int]) -> bool:
    """The sweep's pool workers and the multiprocessing resource tracker exist."""
    lines = [_cmdline(pid) for pid in alive]
    return any("resource_tracker" in c for c in lines) and any(
        "multiprocessing" in c and "resource_tracker" not in c for c in lines
    )


def _folders(path: Path) -> list[Path]:
    """The folders in ``path`` (a failed or stopped report leaves none)."""
    return [p for p in path.iterdir() if p.is_dir()]


def _last_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[-1] if lines else ""


def _assert_ended_by(command, sig: int, program: str) -> None:
    """``fuzzytrack PROGRAM``'s main process died of ``sig`` (SIGKILL) or ended on it cleanly.

    Ending cleanly: exit status ``128 + sig``, no traceback, and a last line of
    ``fuzzytrack PROGRAM: terminated`` (SIGTERM) or ``...: interrupted`` (SIGINT).
    """
    status = command.reap()
    if sig == signal.SIGKILL:
        assert status == -signal.SIGKILL
        return
    err = command.stderr()
    assert status == 128 + sig, err
    assert "Traceback" not in err
    name = "terminated" if sig == signal.SIGTERM else "interrupted"
    assert _last_line(err).startswith(f"fuzzytrack {program}: {name}"), err


@pytest.mark.parametrize(
    ("sig", "moment"),
    [
        (signal.SIGKILL, "workers"),
        (signal.SIGKILL, "grandchild"),
        (signal.SIGTERM, "grandchild"),
        (signal.SIGINT, "grandchild"),
    ],
)
def test_report_killed_in_its_main_process_alone_leaves_no_process(run, tmp_path, sig, moment):
    out = tmp_path / "report"
    command = run(_fuzzytrack("report", "--quick", "--out", str(out)))
    reached = _workers if moment == "workers" else _grandchild(command.proc.pid)
    command.wait_for(reached, f"the report's {moment}")
    os.kill(command.proc.pid, sig)
    assert command.remaining() == {}
    _assert_ended_by(command, sig, "report")
    if sig != signal.SIGKILL:
        assert _folders(tmp_path) == [], "the report's temporary folder is left"


def test_report_interrupted_from_a_terminal_ends_cleanly(run, tmp_path):
    """Ctrl-C sends SIGINT to the whole foreground group: main, workers and theirs."""
    out = tmp_path / "report"
    command = run(_fuzzytrack("report", "--quick", "--out", str(out)))
    command.wait_for(_grandchild(command.proc.pid), "a worker's worker")
    os.killpg(command.proc.pid, signal.SIGINT)
    assert command.remaining() == {}
    status = command.reap()
    err = command.stderr()
    assert status == 130, err
    assert "Traceback" not in err
    assert _last_line(err) == "fuzzytrack report: interrupted", err
    assert _folders(tmp_path) == [], "the report's temporary folder is left"


@pytest.mark.parametrize(
    ("sig", "moment"),
    [
        (signal.SIGKILL, "pool"),
        (signal.SIGKILL, "row"),
        (signal.SIGTERM, "row"),
        (signal.SIGINT, "pool"),
    ],
)
def test_sweep_killed_in_its_main_process_alone_leaves_no_process(run, tmp_path, sig, moment):
    spec, out = tmp_path / "spec.toml", tmp_path / "s"
    spec.write_text(SWEEP_SPEC)
    command = run(_fuzzytrack("sweep", str(spec), "--out", str(out), "--workers", "2"))
    command.wait_for(_pool, "the sweep's pool workers and resource tracker")
    if moment == "row":  # the workers are computing
        command.wait_for(lambda _: _rows(out) > 0, "the first row")
    os.kill(command.proc.pid, sig)
    assert command.remaining(BOOTSTRAP_S if moment == "pool" else GONE_S) == {}
    _assert_ended_by(command, sig, "sweep")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGTERM, signal.SIGINT])
def test_bench_killed_in_its_main_process_alone_leaves_no_process(run, tmp_path, sig):
    """The bench's report section runs ``fuzzytrack report`` in a child, which has workers."""
    command = run(_fuzzytrack("bench", "--only", "report", "--repeats", "1"))
    command.wait_for(_grandchild(command.proc.pid), "the benchmarked report's workers")
    os.kill(command.proc.pid, sig)
    assert command.remaining() == {}
    _assert_ended_by(command, sig, "bench")


@pytest.mark.parametrize("delay", [0.1, 0.3, 0.5])
def test_sweep_interrupted_from_a_terminal_while_its_workers_start_ends_cleanly(
    run, tmp_path, delay
):
    """Ctrl-C while the spawned workers start up: no traceback from them, nothing left.

    Where in its start-up a worker is at ``delay`` varies from run to run, hence
    a few delays.
    """
    spec = tmp_path / "spec.toml"
    spec.write_text(SWEEP_SPEC)
    command = run(_fuzzytrack("sweep", str(spec), "--out", str(tmp_path / "s"), "--workers", "2"))
    command.wait_for(_pool, "the sweep's pool workers and resource tracker")
    time.sleep(delay)  # inside the workers' start-up (imports), where they used to raise
    os.killpg(command.proc.pid, signal.SIGINT)
    assert command.remaining() == {}
    status = command.reap()
    err = command.stderr()
    assert status == 130, err
    assert "Traceback" not in err
    assert _last_line(err) == "fuzzytrack sweep: interrupted", err


def _rows(out: Path) -> int:
    """Rows the sweep in ``out`` has written so far."""
    try:
        return len((out / "rows.jsonl").read_text().splitlines())
    except OSError:
        return 0


@pytest.mark.parametrize("mode", ["main", "worker"])
def test_a_failed_report_step_leaks_nothing(run, tmp_path, mode):
    """A step fails while a worker waits for a worker it started itself."""
    out, pids = tmp_path / "parent" / "report", tmp_path / "pids.txt"
    script = tmp_path / "failing_report.py"
    script.write_text(textwrap.dedent(FAILING_REPORT))
    command = run([sys.executable, str(script), mode, str(out), str(pids)])
    status = command.reap()
    assert status == 1, command.stderr()
    assert "failed" in command.stderr()
    assert command.remaining() == {}
    time.sleep(2.0)  # past the moment the grandchild would have written its figure
    assert list((tmp_path / "parent").rglob("late.png")) == []
    assert _folders(tmp_path / "parent") == [], "the report's temporary folder is re-created"


@pytest.mark.parametrize("how", ["kernel", "watch"])
def test_a_bound_child_ends_with_its_parent(run, tmp_path, how):
    script = tmp_path / "orphaning_parent.py"
    script.write_text(textwrap.dedent(ORPHANING_PARENT))
    pid_file = tmp_path / "child.pid"
    command = run([sys.executable, str(script), how, str(pid_file)])
    assert command.reap() == 0, command.stderr()
    child = int(pid_file.read_text())
    assert command.remaining() == {}
    assert _stat(child) is None or _stat(child)[0] in "ZX"


def test_termination_signals_raise_terminated_inside_the_block_only():
    before = signal.getsignal(signal.SIGHUP)
    with pytest.raises(Terminated) as caught, signals_as_exceptions():
        os.kill(os.getpid(), signal.SIGHUP)
        time.sleep(5)  # the handler raises before this ends
    assert caught.value.signum == signal.SIGHUP
    assert signal.getsignal(signal.SIGHUP) is before


def test_a_sigint_another_thread_receives_is_held_until_the_block_ends():
    """The kernel may hand a process-directed SIGINT to any thread that does not block it;
    Python then raises KeyboardInterrupt in the main thread, inside the block unless the
    handler is held too.  It must arrive once, after the block."""
    before = signal.getsignal(signal.SIGINT)
    ready, sent = threading.Event(), threading.Event()

    def other_thread() -> None:  # SIGINT not blocked here: the kernel may deliver it here
        ready.wait(5)
        os.kill(os.getpid(), signal.SIGINT)
        sent.set()

    worker = threading.Thread(target=other_thread)
    worker.start()
    reached_the_end = False
    with pytest.raises(KeyboardInterrupt):
        with interrupts_held():
            ready.set()
            assert sent.wait(5)
            time.sleep(0.2)  # ample time for the handler to run, were it not held
            reached_the_end = True
        time.sleep(5)  # raised at the block's end, before this ends
    worker.join()
    assert reached_the_end
    assert signal.getsignal(signal.SIGINT) is before


def _pipe_read_ends() -> set[str]:
    """The pipes this process holds a read end of, as ``pipe:[inode]``."""
    ends = set()
    for fd in os.listdir("/proc/self/fd"):
        try:
            target = os.readlink(f"/proc/self/fd/{fd}")
            info = Path(f"/proc/self/fdinfo/{fd}").read_text()
        except OSError:
            continue
        flags = int(re.search(r"flags:\s+([0-7]+)", info).group(1), 8)
        if target.startswith("pipe:") and flags & os.O_ACCMODE == os.O_RDONLY:
            ends.add(target)
    return ends


def test_a_worker_holds_no_read_end_of_its_own_pipe_or_of_its_siblings():
    sibling = Background(time.sleep, 30)
    try:
        work = Background(_pipe_read_ends)
        ends = [fd for w in (sibling, work) for fd in (w._recv.fileno(), w._progress)]
        theirs = {os.readlink(f"/proc/self/fd/{fd}") for fd in ends}
        assert len(theirs) == 4  # the result and the progress pipe of each
        assert theirs <= _pipe_read_ends()
        assert work.result().isdisjoint(theirs)
    finally:
        sibling.cancel()


def _reporting(n: int) -> int:
    """Reports ``n`` steps of progress, the last one at fraction 1; returns ``n``."""
    for i in range(1, n + 1):
        report_progress(i / n, f"step {i} of {n}")
    return n


def test_a_child_reports_progress_and_the_parent_receives_it():
    received: list[tuple[float, str]] = []
    assert Background(_reporting, 3).result(lambda *r: received.append(r)) == 3
    assert received, "no progress received"
    assert received[-1] == (1.0, "step 3 of 3")  # sent before the result: always read
    fractions = [f for f, _ in received]
    assert fractions == sorted(fractions)


def test_progress_of_a_grandchild_reaches_the_parent():
    received: list[tuple[float, str]] = []
    assert Background(_waiting_for_a_child, 2).result(lambda *r: received.append(r)) == 2
    assert received[-1] == (1.0, "step 2 of 2")


def _waiting_for_a_child(n: int) -> int:
    return Background(_reporting, n).result()  # no callback: passed on to the parent


def test_report_progress_outside_a_worker_says_so():
    assert report_progress(0.5, "not in a worker") is False


def test_a_child_reporting_more_than_the_pipe_holds_does_not_block():
    """Nobody reads while the child reports (the parent is busy elsewhere): reports that
    find the pipe full are dropped, and the child finishes."""
    with _hang_guard():
        work = Background(_reporting, 200_000)  # ~5 MB of reports, a pipe holds 64 KiB
        received: list[tuple[float, str]] = []
        assert work.result(lambda *r: received.append(r)) == 200_000
    assert received[-1] == (1.0, "step 200000 of 200000")


def _reporting_once_released(flag: str) -> str:
    while not os.path.exists(flag):
        time.sleep(0.01)
    _reporting(1000)
    return "finished"


def test_a_child_reporting_after_the_parent_stopped_reading_finishes(tmp_path):
    flag = tmp_path / "released"
    with _hang_guard():
        work = Background(_reporting_once_released, str(flag))
        os.close(work._progress)  # the parent stops reading progress for good
        work._progress = None
        flag.write_text("")
        assert work.result() == "finished"


#: A parent whose child reports progress without end; it writes the child's pid and
#: then waits, never reading, until it is killed.
REPORTING_PARENT = """
import sys, time
from fuzzytrack.controller.background import Background, report_progress

def forever():
    while True:
        report_progress(0.5, "still working")

work = Background(forever)
with open(sys.argv[1], "w") as f:
    f.write(str(work._proc.pid))
time.sleep(60)
"""


def test_a_child_reporting_after_its_parent_has_gone_does_not_linger(run, tmp_path):
    script = tmp_path / "reporting_parent.py"
    script.write_text(textwrap.dedent(REPORTING_PARENT))
    pid_file = tmp_path / "child.pid"
    command = run([sys.executable, str(script), str(pid_file)])
    command.wait_for(lambda alive: pid_file.exists() and len(alive) >= 1, "the reporting child")
    child = int(pid_file.read_text())
    command.proc.kill()
    assert command.reap() == -signal.SIGKILL
    assert command.remaining() == {}
    assert _stat(child) is None or _stat(child)[0] in "ZX"


@contextmanager
def _hang_guard(seconds: int = 120):
    """Fail (not hang) if the block never ends: a limit for hangs, not a timing."""

    def hung(signum, frame):
        raise AssertionError(f"still blocked after {seconds} s")

    before = signal.signal(signal.SIGALRM, hung)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, before)


def test_a_result_larger_than_a_pipe_buffer_is_collected():
    assert Background(np.ones, 1_000_000).result().sum() == 1_000_000

"""A warm process that runs the workflow's Python scripts: imported once, forked per job.

Each job of a ``script:`` rule is a new Python process, and before it does any work it
imports numpy, pandas, scipy, statsmodels, numba and matplotlib: a second or two of CPU per
job. The job server is started when a local run has enough script jobs
(:data:`MIN_JOBS`); it imports, once, every module that the run's scripts import (the
package modules they run, :func:`gyroakf.pipeline.codedeps.closure`, and what those
import), and then forks one child per job. The child is the job: it takes the environment
Snakemake gives the job's process, the working directory and the script, runs it as
``__main__`` and ends. Its exit status and resource use (``wait4``) go back to Snakemake,
which writes them to the job's benchmark file as it would for a process of its own.

A job that finds no server (not started, or still importing) runs as a process of its
own, as do jobs with more than one thread or a conda, container or module environment,
every job of a ``--debug`` run, and every job when ``GYROAKF_JOB_SERVER=0``. The server ends
with the run or when Snakemake's process is gone, and its children with it; when a file of
the package changes (a job forked after an edit would run the old code) it takes no more
jobs and ends once those under way have.

Two things a fork cannot give a job that a process of its own has: its own seed of
Python's string hashes (the jobs share the server's) and Snakemake's standard input (the
server's is /dev/null; a ``--debug`` run, whose jobs may read the terminal, starts no
server).
"""

from __future__ import annotations

import ast
import atexit
import contextlib
import importlib
import json
import os
import select
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from gyroakf.pipeline import codedeps

#: Script jobs a run needs for the server to pay: it imports the union of their imports in
#: 2.1 s of CPU, what two to four jobs' own imports cost (in the tests' tiny run, each a
#: process of its own as Snakemake samples it, then served: allan 2.99 -> 1.27 s, forensic
#: 0.98 -> 0.26 s, mle_noise 0.99 -> 0.23 s), and the jobs that start while it imports run
#: as before.
MIN_JOBS = 6
#: Snakemake's thread variables (snakemake.shell): served jobs have one thread.
THREAD_VARIABLES = ("OMP_NUM_THREADS", "GOTO_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                    "VECLIB_MAXIMUM_THREADS", "NUMEXPR_NUM_THREADS")
_PR_SET_PDEATHSIG, _PR_SET_NAME = 1, 15
_HANDLED = {signal.SIGTERM, signal.SIGCHLD}  # the server's own handlers, not its children's


def preload_modules(scripts) -> list[str]:
    """The modules the scripts import, in the order the server imports them: the package
    first (it sets numba's cache directory before numba is imported), then the package
    modules the scripts run, then every other module imported anywhere in the scripts or in
    those package modules (function-local imports too)."""
    graph = codedeps.graph()
    ours = sorted({m for s in scripts for m in codedeps.closure(codedeps.script_modules(s))
                   if m in graph and m != "__init__"})
    others = set()
    sources = [codedeps.script_source(Path(s)) for s in scripts]
    sources += [codedeps.module_file(m).read_text(encoding="utf-8") for m in ours]
    for text in sources:
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                others.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                others.add(node.module)
    others = {m for m in others if m.split(".")[0] != codedeps.PACKAGE and m != "__main__"}
    return [codedeps.PACKAGE] + [f"{codedeps.PACKAGE}.{m}" for m in ours] + sorted(others)


def job_environment(threads: int, resources, environ=None) -> dict[str, str]:
    """The environment Snakemake gives a script job's process (snakemake.shell): its own,
    with the thread variables set to the job's threads and TMPDIR to its tmpdir."""
    env = dict(os.environ if environ is None else environ)
    env.update(dict.fromkeys(THREAD_VARIABLES, str(threads)))
    if tmpdir := resources.get("tmpdir"):
        env.update(dict.fromkeys(("TMPDIR", "TMP", "TEMPDIR", "TEMP"), str(tmpdir)))
    return env


def serve(path: str, parent: int, scripts: list[str]) -> None:
    """The server: import what ``scripts`` import (:func:`preload_modules`, :func:`_preload`;
    here, not in Snakemake's process, where it would hold up the run's first jobs: 0.38 s of
    parsing for the pipeline's scripts), listen on the Unix socket ``path``
    and fork a child per request (:func:`run_job`) until SIGTERM or until the process
    ``parent`` (Snakemake's) is gone; after a file of the package changed, until the jobs
    under way have ended."""
    signal.pthread_sigmask(signal.SIG_SETMASK, ())  # none blocked, whatever the starting thread's
    interrupt = signal.getsignal(signal.SIGINT)  # the jobs': ignored when Snakemake's is (nohup)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a ^C reaches the jobs: they report it
    if (loaded := _preload(preload_modules(scripts))) is not None:
        _Loop(parent, interrupt, *loaded).run(path)


def _preload(modules: list[str]):
    """Import ``modules``; return (the environment before, what the imports added to it, the
    package's files and their mtimes), or None when an import started a thread: a fork
    copies only the forking thread, and with it the locks the others may hold."""
    start_env = dict(os.environ)
    from gyroakf.io.validation import without_slow_format_checkers

    without_slow_format_checkers()  # as the scripts that import nbformat do first
    for name in modules:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - the job that imports it reports it, as without a server
            pass
    if (threads := _thread_count()) > 1:
        print(f"job server: not started: its imports started {threads - 1} thread(s); each job runs "
              "as a process of its own", file=sys.stderr)
        return None
    imported_env = {k: v for k, v in os.environ.items() if start_env.get(k) != v}  # e.g. NUMBA_CACHE_DIR
    import gc

    gc.collect()
    gc.freeze()  # the children's collections skip what the server imported
    return start_env, imported_env, _package_files()


def _thread_count() -> int:
    """The process's threads, native ones too where the system lists them (Linux)."""
    try:
        return len(os.listdir("/proc/self/task"))
    except OSError:
        return threading.active_count()


def _package_files() -> dict[str, int]:
    """{file: mtime in ns} of the package's source and data files (read at every request: the
    caches' folders, a thousand files, are not walked)."""
    out = {}
    for folder, subfolders, names in os.walk(codedeps.PKG_DIR):
        subfolders[:] = [d for d in subfolders if d != "__pycache__"]
        for name in names:
            path = os.path.join(folder, name)
            out[path] = os.stat(path).st_mtime_ns
    return out


class _Loop:
    """The server's loop: its jobs by their clients' connections, and the state a child
    needs to become its job."""

    def __init__(self, parent: int, interrupt, start_env: dict, imported_env: dict, files: dict):
        self.parent, self.interrupt = parent, interrupt
        self.start_env, self.imported_env, self.files = start_env, imported_env, files
        self.jobs: dict[socket.socket, int] = {}
        self.unwanted: set[socket.socket] = set()  # clients gone: their jobs were sent SIGTERM
        self.stop = False

    def run(self, path: str) -> None:
        self.wake_r, self.wake_w = os.pipe()  # SIGCHLD and SIGTERM wake the select
        os.set_blocking(self.wake_w, False)
        signal.set_wakeup_fd(self.wake_w)
        signal.signal(signal.SIGCHLD, lambda *_: None)
        signal.signal(signal.SIGTERM, lambda *_: setattr(self, "stop", True))
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.listener.bind(path + ".new")
        self.listener.listen(64)
        os.replace(path + ".new", path)  # clients see the socket only once it accepts
        self.path = path
        try:
            # After a package file changed (self.listener None) the jobs under way end as usual.
            while not self.stop and os.getppid() == self.parent and (self.listener or self.jobs):
                watched = [self.wake_r, *(c for c in self.jobs if c not in self.unwanted)]
                ready, _, _ = select.select(watched + ([self.listener] if self.listener else []), [], [], 1.0)
                if self.wake_r in ready:
                    os.read(self.wake_r, 4096)
                for conn in [c for c in ready if c in self.jobs]:  # its client is gone: so is the job
                    self.unwanted.add(conn)
                    os.kill(self.jobs[conn], signal.SIGTERM)
                if self.listener is not None and self.listener in ready:
                    self.accept()
                self.reap()
                self.unwanted &= self.jobs.keys()
        finally:
            for pid in self.jobs.values():
                os.kill(pid, signal.SIGTERM)
            self.close()
            with contextlib.suppress(OSError):
                os.rmdir(os.path.dirname(path))  # Server made it for the socket; Snakemake may be gone

    def close(self) -> None:
        """Accept no more jobs: the socket closed and removed (clients run their scripts)."""
        if self.listener is not None:
            self.listener.close()
            self.listener = None
            with contextlib.suppress(OSError):
                os.unlink(self.path)

    def accept(self) -> None:
        """Read a request and fork its job. A client gone before it, a fork refused or a file
        of the package changed since the imports leaves nothing started (the client then runs
        the script itself); after a change the server accepts no more jobs, and ends when
        those under way have."""
        conn, _ = self.listener.accept()
        try:
            conn.settimeout(10)  # a stalled client does not hold up the others
            request = json.loads(_read_line(conn))
            if (changed := _changed(self.files)) is not None:
                print(f"job server: closed: {changed} changed during the run; the jobs under way end "
                      "as usual, the rest run as processes of their own", file=sys.stderr)
                self.close()
                conn.close()
                return
            sys.stdout.flush()
            sys.stderr.flush()  # or each child would write the server's buffered output again
            # Blocked across the fork: a SIGTERM sent before the child has its own handlers
            # waits for them, instead of running the server's in the child.
            server, pid = os.getpid(), -1
            signal.pthread_sigmask(signal.SIG_BLOCK, _HANDLED)
            try:
                pid = os.fork()
            finally:
                if pid != 0:
                    signal.pthread_sigmask(signal.SIG_UNBLOCK, _HANDLED)
        except (OSError, EOFError, ValueError):
            conn.close()
            return
        if pid == 0:
            try:
                self.become_job(request, conn, server)
            finally:  # whatever escapes the job's own exit stays in the child
                os._exit(1)
        self.jobs[conn] = pid
        try:
            conn.sendall(json.dumps({"pid": pid}).encode() + b"\n")
        except OSError:
            self.unwanted.add(conn)
            os.kill(pid, signal.SIGTERM)

    def reap(self) -> None:
        """Send each ended child's exit status and resource use to its client."""
        by_pid = {pid: conn for conn, pid in self.jobs.items()}
        while by_pid:
            try:
                pid, status, ru = os.wait4(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            if (conn := by_pid.pop(pid, None)) is None:
                continue
            del self.jobs[conn]
            rss_mb = ru.ru_maxrss / (2 ** 20 if sys.platform == "darwin" else 1024)  # bytes there, KiB here
            result = {"status": os.waitstatus_to_exitcode(status), "cpu_s": ru.ru_utime + ru.ru_stime,
                      "max_rss_mb": rss_mb}
            with contextlib.suppress(OSError):
                conn.sendall(json.dumps(result).encode() + b"\n")
            conn.close()

    def become_job(self, request: dict, conn: socket.socket, server: int) -> None:
        """In the child: the job's signals, environment (what it differs in from the
        server's start, and what the server's imports set), working directory, argv and path,
        then its script as ``__main__`` (:func:`_run_script`). Never returns."""
        signal.set_wakeup_fd(-1)
        for fd in (self.wake_r, self.wake_w):
            os.close(fd)
        for c in (self.listener, conn, *self.jobs):
            c.close()  # their descriptors; the socket's path stays the server's
        for sig in _HANDLED:
            signal.signal(sig, signal.SIG_DFL)
        signal.signal(signal.SIGINT, self.interrupt)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HANDLED)  # a SIGTERM sent meanwhile ends it here
        _die_with_parent(signal.SIGKILL)
        if os.getppid() != server:
            os._exit(1)  # the server ended before the line above
        env = request["env"]
        for k in self.start_env.keys() - env.keys():
            os.environ.pop(k, None)
        os.environ.update({k: v for k, v in env.items() if self.start_env.get(k) != v})
        for k, v in self.imported_env.items():
            os.environ.setdefault(k, v)
        tempfile.tempdir = None  # TMPDIR is the job's
        # The server's exit handlers run at each job's exit, as the same imports register them
        # in a process of its own; not matplotlib's removal of a config folder it made for the
        # server (an unwritable HOME), which the later jobs share.
        atexit.unregister(shutil.rmtree)
        if "numpy" in sys.modules:  # a fresh process's global generator, not the server's copy
            sys.modules["numpy"].random.seed()
        _name_process(request["script"])
        os.chdir(request["cwd"])
        _run_script(request["script"])


def _changed(files: dict[str, int]) -> str | None:
    """A file of the package whose mtime differs from the server's imports' (or that is gone,
    or new), or None: a job forked after an edit would run the old code."""
    now = _package_files()
    return next((f for f in files.keys() | now.keys() if files.get(f) != now.get(f)), None)


def _run_script(script: str) -> None:
    """Run ``script`` as ``python script`` would, and end the process as its interpreter
    would: the exit status of SystemExit, an uncaught exception reported through
    ``sys.excepthook`` (from the script's frame on) with status 1, a KeyboardInterrupt by
    SIGINT; non-daemon threads waited for, the exit handlers run, the streams flushed (120
    when that fails, as CPython's)."""
    code, interrupted = 1, False
    try:
        sys.argv = [script]
        sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
        import runpy

        runpy.run_path(script, run_name="__main__")
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if not isinstance(e.code, int | None):
            print(e.code, file=sys.stderr)
    except BaseException as e:  # noqa: BLE001 - as the interpreter reports an uncaught one
        interrupted = isinstance(e, KeyboardInterrupt)
        tb = e.__traceback__  # from the script's frame on, without runpy's and this module's
        while tb is not None and tb.tb_frame.f_code.co_filename != script:
            tb = tb.tb_next
        # (a SyntaxError has no frame of the script: its message names the line)
        sys.excepthook(type(e), e.with_traceback(tb), tb)
    try:
        for t in threading.enumerate():  # as the interpreter waits for them at exit
            if t is not threading.main_thread() and not t.daemon:
                t.join()
        atexit._run_exitfuncs()
        for stream in (sys.stdout, sys.stderr):
            if stream is not None and not stream.closed:
                stream.flush()
    except BaseException:  # noqa: BLE001
        code = 120
    if interrupted:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        os.kill(os.getpid(), signal.SIGINT)
    os._exit(code)


def _read_line(conn: socket.socket) -> bytes:
    """One request: a line of JSON."""
    data = b""
    while not data.endswith(b"\n"):
        chunk = conn.recv(65536)
        if not chunk:
            raise EOFError("the client closed the connection before its request ended")
        data += chunk
    return data


def _name_process(script: str) -> None:
    """The job's process named after its script (Snakemake's copy, tmpXXXX.allan.py: 'allan')
    where top and ps -o comm show it; its command line stays the server's."""
    name = Path(script).name.split(".")[-2] if Path(script).name.count(".") > 1 else Path(script).stem
    _prctl(_PR_SET_NAME, name.encode()[:15])


def _die_with_parent(sig) -> None:
    """This process gets ``sig`` when the thread that started it ends (a server's children:
    its one thread)."""
    _prctl(_PR_SET_PDEATHSIG, int(sig))


def _prctl(option: int, value) -> None:
    """Linux's prctl(2); elsewhere nothing."""
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(option, value)


def run_job(path: str, script: str, cwd: str, env: dict) -> dict | None:
    """Run ``script`` in a child of the server at ``path``: its {status, cpu_s, max_rss_mb},
    or None when no server accepts (the caller runs the script itself). Raises
    RuntimeError when the server ended while the job ran (its outcome is unknown)."""
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        conn.connect(path)
    except OSError:
        conn.close()
        return None
    with conn, conn.makefile("rb") as replies:
        try:
            conn.sendall(json.dumps({"script": script, "cwd": cwd, "env": env}).encode() + b"\n")
            started = replies.readline()
        except OSError:
            started = b""
        if not started:  # the server ended, or refused, before it forked: nothing ran
            return None
        done = replies.readline()
    if not done:
        raise RuntimeError(f"{script}: the job server ended while the job ran "
                           "(GYROAKF_JOB_SERVER=0 runs each job as a process of its own)")
    return json.loads(done)


class Server:
    """A job server for the Python ``scripts`` of a run (:func:`start`); :meth:`stop` ends it."""

    def __init__(self, scripts: list[str], jobs: int = 0):
        self.jobs = jobs  # the run's jobs it can run
        self._restore = None  # Snakemake's own runner while ours is in its place (route)
        self.dir = tempfile.mkdtemp(prefix="gyroakf-jobs-")  # short: a socket path has ~100 bytes
        self.path = os.path.join(self.dir, "socket")
        env = dict(os.environ, **dict.fromkeys(THREAD_VARIABLES, "1"))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "gyroakf.pipeline.jobserver", self.path, str(os.getpid()), *scripts],
            stdin=subprocess.DEVNULL, env=env)

    def route(self) -> None:
        """Send Snakemake's Python-script jobs here: its runner (``PythonScript.execute_script``)
        replaced by one that asks this server, and that runs the script as Snakemake would
        where the server cannot (see the module's docstring) or is not listening yet."""
        from snakemake.script import PythonScript

        own = self._restore = PythonScript.execute_script
        path = self.path

        def execute_script(script, fname, edit=False):
            if (script.container_img is not None or script.conda_env is not None
                    or script.env_modules is not None or script.threads != 1):
                return own(script, fname, edit)
            t0 = time.perf_counter()
            env = job_environment(script.threads, script.resources)
            result = run_job(path, os.path.abspath(fname), os.getcwd(), env)
            if result is None:
                return own(script, fname, edit)
            if (record := script.bench_record) is not None:
                record.running_time = time.perf_counter() - t0
                record.cpu_time = result["cpu_s"]
                record.cpu_usage = 100 * result["cpu_s"]  # percent-seconds, as its sampler sums
                record.max_rss = result["max_rss_mb"]
                record.data_collected = True
            if result["status"]:
                raise subprocess.CalledProcessError(result["status"], f"{sys.executable} {fname}")

        PythonScript.execute_script = execute_script

    def stop(self) -> None:
        """End the server (and any job still running in it), put Snakemake's own runner back
        and remove the socket's folder; again, nothing."""
        if self._restore is not None:
            from snakemake.script import PythonScript

            PythonScript.execute_script, self._restore = self._restore, None
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        shutil.rmtree(self.dir, ignore_errors=True)  # the socket, left by a server killed


def served_scripts(workflow) -> list[str]:
    """The scripts of the jobs a Snakemake run will run that the server can run: Python
    scripts of one-thread jobs, in a run that deploys no software (conda, containers,
    environment modules) and is not debugging (whose jobs read the terminal). A job with a
    shadow directory is a Snakemake process of its own, without this run's hooks."""
    if workflow.deployment_settings.deployment_method or workflow.execution_settings.debug:
        return []
    out = []
    for job in workflow.dag.needrun_jobs():
        rule = job.rule
        if not rule.script or not str(rule.script).endswith(".py") or job.threads != 1 or job.is_shadow:
            continue
        base = rule.basedir.get_path_or_uri(secret_free=True)
        out.append(os.path.normpath(os.path.join(base, str(rule.script))))
    return out


def start(workflow) -> Server | None:
    """For a local run with at least :data:`MIN_JOBS` jobs the server can run: start it and
    route those jobs to it (Snakemake's Python-script runner patched). None otherwise."""
    if os.environ.get("GYROAKF_JOB_SERVER", "1") == "0" or not workflow.local_exec:
        return None
    try:
        scripts = served_scripts(workflow)
        if len(scripts) < MIN_JOBS:
            return None
        server = Server(sorted(set(scripts)), len(scripts))
    except Exception as e:  # noqa: BLE001 - e.g. Snakemake's objects changed: the run goes on without
        print(f"job server: not started ({type(e).__name__}: {e}); each job runs as a process of its own",
              file=sys.stderr)
        return None
    server.route()
    return server


if __name__ == "__main__":
    del sys.path[0]  # the working directory, which `python -m` puts first and a script's path has not
    serve(sys.argv[1], int(sys.argv[2]), sys.argv[3:])

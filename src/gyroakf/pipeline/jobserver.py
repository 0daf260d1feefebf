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
own, as do jobs with more than one thread, a conda or container environment, a shadow
directory or an edited notebook, and every job when ``GYROAKF_JOB_SERVER=0``. The server
ends with the run (or when Snakemake's process is gone), and its children with it.
"""

from __future__ import annotations

import ast
import atexit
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

#: Script jobs a run needs for the server to pay: it imports the union of their imports
#: (measured: about as much CPU as two or three jobs' own imports).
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


def _name_process(script: str) -> None:
    """Linux: the job's process named after its script (Snakemake's copy, tmpXXXX.allan.py:
    'allan') where top and ps -o comm show it; its command line stays the server's."""
    if sys.platform.startswith("linux"):
        import ctypes

        name = Path(script).name.split(".")[-2] if Path(script).name.count(".") > 1 else Path(script).stem
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_NAME, name.encode()[:15])


def _die_with_parent(sig) -> None:
    """Linux: this process gets ``sig`` when the thread that started it ends (a server's
    children: its one thread)."""
    if sys.platform.startswith("linux"):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, int(sig))


def serve(path: str, modules: list[str]) -> None:
    """The server's loop: import ``modules``, listen on the Unix socket ``path``, and fork a
    child per request (:func:`run_job`) until SIGTERM or until its parent is gone."""
    parent = os.getppid()
    signal.pthread_sigmask(signal.SIG_SETMASK, ())  # none blocked, whatever the starting thread's mask
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # a ^C reaches the children: they report it
    start_env = dict(os.environ)
    from gyroakf.io.validation import without_slow_format_checkers

    without_slow_format_checkers()  # as the scripts that import nbformat do first
    for name in modules:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - the job that imports it reports it, as without a server
            pass
    imported_env = {k: v for k, v in os.environ.items() if start_env.get(k) != v}  # e.g. NUMBA_CACHE_DIR
    if threading.active_count() > 1:  # a fork would copy the other threads' locks, maybe held
        print(f"job server: not started: an import started a thread ({threading.enumerate()[1].name}); "
              "each job runs as a process of its own", file=sys.stderr)
        return
    import gc

    gc.collect()
    gc.freeze()  # the children's collections skip what the server imported
    wake_r, wake_w = os.pipe()
    os.set_blocking(wake_w, False)
    signal.set_wakeup_fd(wake_w)
    signal.signal(signal.SIGCHLD, lambda *_: None)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    listener.bind(path + ".new")
    listener.listen(64)
    os.replace(path + ".new", path)  # clients see the socket only once it accepts
    jobs: dict[socket.socket, int] = {}
    unwanted: set[socket.socket] = set()
    try:
        while not stop and os.getppid() == parent:
            watched = [c for c in jobs if c not in unwanted]
            ready, _, _ = select.select([listener, wake_r, *watched], [], [], 1.0)
            if wake_r in ready:
                os.read(wake_r, 4096)
            for conn in [c for c in ready if c in jobs]:  # its client is gone: so is the job
                unwanted.add(conn)
                os.kill(jobs[conn], signal.SIGTERM)
            if listener in ready:
                _accept(listener, jobs, unwanted, (start_env, imported_env, wake_r, wake_w))
            _reap(jobs)
            unwanted &= jobs.keys()
    finally:
        for pid in jobs.values():
            os.kill(pid, signal.SIGTERM)
        listener.close()
        os.unlink(path)
        try:  # its folder too (Server made it for the socket): Snakemake may be gone
            os.rmdir(os.path.dirname(path))
        except OSError:
            pass


def _accept(listener, jobs: dict, unwanted: set, child_args) -> None:
    """Read a request and fork its job; a client gone before it, or a fork refused, leaves
    nothing started (the client then runs the script itself)."""
    conn, _ = listener.accept()
    server = os.getpid()
    try:
        request = json.loads(_read_line(conn))
        # Blocked across the fork: a SIGTERM sent before the child has its own handlers waits
        # for them, instead of running the server's in the child.
        signal.pthread_sigmask(signal.SIG_BLOCK, _HANDLED)
        pid = os.fork()
    except (OSError, EOFError, ValueError):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _HANDLED)
        conn.close()
        return
    if pid == 0:
        listener.close()
        for other in jobs:
            other.close()
        _child(request, server, *child_args)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _HANDLED)
    jobs[conn] = pid
    try:
        conn.sendall(json.dumps({"pid": pid}).encode() + b"\n")
    except OSError:
        unwanted.add(conn)
        os.kill(pid, signal.SIGTERM)


def _read_line(conn: socket.socket) -> bytes:
    data = b""
    while not data.endswith(b"\n"):
        chunk = conn.recv(65536)
        if not chunk:
            raise EOFError("the client closed the connection before its request ended")
        data += chunk
    return data


def _reap(jobs: dict) -> None:
    """Send each ended child's exit status and resource use to its client."""
    by_pid = {pid: conn for conn, pid in jobs.items()}
    while by_pid:
        try:
            pid, status, ru = os.wait4(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        conn = by_pid.pop(pid, None)
        if conn is None:
            continue
        del jobs[conn]
        result = {"status": os.waitstatus_to_exitcode(status), "cpu_s": ru.ru_utime + ru.ru_stime,
                  "max_rss_mb": ru.ru_maxrss / 1024}
        try:
            conn.sendall(json.dumps(result).encode() + b"\n")
        except OSError:
            pass
        conn.close()


def _child(request: dict, server: int, start_env: dict, imported_env: dict, wake_r: int, wake_w: int) -> None:
    """Become the job: the job's environment (what it differs in from the server's start,
    and what the server's imports set), working directory, argv and path, then its script
    as ``__main__``. Never returns."""
    signal.set_wakeup_fd(-1)
    os.close(wake_r)
    os.close(wake_w)
    for sig in _HANDLED:
        signal.signal(sig, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _HANDLED)  # a SIGTERM sent meanwhile ends it here
    _die_with_parent(signal.SIGKILL)
    if os.getppid() != server:  # the server ended before the line above
        os._exit(1)
    _name_process(request["script"])
    code, script = 1, request["script"]
    try:
        env = request["env"]
        for k in start_env.keys() - env.keys():
            os.environ.pop(k, None)
        os.environ.update({k: v for k, v in env.items() if start_env.get(k) != v})
        for k, v in imported_env.items():
            os.environ.setdefault(k, v)
        os.chdir(request["cwd"])
        sys.argv = [script]
        sys.path.insert(0, os.path.dirname(os.path.abspath(script)))  # as `python script` has it
        if "numpy" in sys.modules:  # a fresh process's global generator, not the server's copy
            sys.modules["numpy"].random.seed()
        import runpy

        runpy.run_path(script, run_name="__main__")
        code = 0
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        if not isinstance(e.code, int | None):
            print(e.code, file=sys.stderr)
    except BaseException as e:  # noqa: BLE001 - as the interpreter reports an uncaught one:
        import traceback  # from the script's frame on, without this module's and runpy's

        tb = e.__traceback__
        while tb is not None and tb.tb_frame.f_code.co_filename != script:
            tb = tb.tb_next
        traceback.print_exception(type(e), e, tb or e.__traceback__)
    finally:
        for t in threading.enumerate():  # as the interpreter waits for them at exit
            if t is not threading.main_thread() and not t.daemon:
                t.join()
        atexit._run_exitfuncs()
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


def run_job(path: str, script: str, cwd: str, env: dict) -> dict | None:
    """Run ``script`` in a child of the server at ``path``: its {status, cpu_s, max_rss_mb},
    or None when no server accepts (the caller runs the script itself)."""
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
        if not started:  # the server ended before it forked: nothing ran
            return None
        done = replies.readline()
    if not done:
        return {"status": -int(signal.SIGKILL), "cpu_s": None, "max_rss_mb": None}
    return json.loads(done)


class Server:
    """A job server started for a run (:func:`start`); :meth:`stop` ends it."""

    def __init__(self, modules: list[str], jobs: int = 0):
        self.jobs = jobs  # the run's jobs it can run
        self._restore = None  # Snakemake's own runner while ours is in its place (route)
        self.dir = tempfile.mkdtemp(prefix="gyroakf-jobs-")  # short: a socket path has ~100 bytes
        self.path = os.path.join(self.dir, "socket")
        env = dict(os.environ, **dict.fromkeys(THREAD_VARIABLES, "1"))
        self.process = subprocess.Popen(
            # -P: the working directory is not on the path, as it is not on a script's
            [sys.executable, "-P", "-m", "gyroakf.pipeline.jobserver", self.path, *modules],
            stdin=subprocess.DEVNULL, env=env)

    def route(self) -> None:
        """Send Snakemake's Python-script jobs here: its runner (``PythonScript.execute_script``)
        replaced by one that asks this server, and that runs the script as Snakemake would
        where the server cannot (see the module's docstring) or is not listening yet."""
        from snakemake.script import PythonScript

        own = self._restore = PythonScript.execute_script
        path = self.path

        def execute_script(script, fname, edit=False):
            if (edit or script.container_img is not None or script.conda_env is not None
                    or script.env_modules is not None or script.shadow_dir or script.threads != 1):
                return own(script, fname, edit)
            t0 = time.perf_counter()
            env = job_environment(script.threads, script.resources)
            result = run_job(path, os.path.abspath(fname), os.getcwd(), env)
            if result is None:
                return own(script, fname, edit)
            if (record := script.bench_record) is not None and result["cpu_s"] is not None:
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
    scripts of one-thread jobs without a shadow directory, in a run that deploys no software
    (conda, containers, environment modules)."""
    if workflow.deployment_settings.deployment_method:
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
    scripts = served_scripts(workflow)
    if len(scripts) < MIN_JOBS:
        return None
    server = Server(preload_modules(sorted(set(scripts))), len(scripts))
    server.route()
    return server


if __name__ == "__main__":
    serve(sys.argv[1], sys.argv[2:])

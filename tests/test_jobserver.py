"""The job server: what it imports, and a served script run as a process of its own would be."""
import json
import os
import signal
import socket
import sys
import textwrap
import time
from pathlib import Path

import pytest

from gyroakf.pipeline import jobserver


def test_preload_lists_the_package_first_then_what_scripts_and_their_modules_import(tmp_path):
    script = tmp_path / "job.py"
    script.write_text("import json\nfrom gyroakf.noise import allan\n\ndef f():\n    import csv\n")
    mods = jobserver.preload_modules([script])
    assert mods[0] == "gyroakf"
    ours = [m for m in mods if m.startswith("gyroakf")]
    assert mods[:len(ours)] == ours  # the package's (numba's cache folder set) before numba
    assert {"gyroakf.noise.allan", "gyroakf.common.jit"} <= set(ours)
    assert {"json", "csv", "numba", "numpy"} <= set(mods)  # csv: a function's own import


def test_job_environment_is_snakemakes_for_the_jobs_threads():
    env = jobserver.job_environment(1, {"tmpdir": "/scratch"}, environ={"HOME": "/h", "OMP_NUM_THREADS": "8"})
    assert env["HOME"] == "/h" and env["TMPDIR"] == env["TEMP"] == "/scratch"
    assert all(env[v] == "1" for v in jobserver.THREAD_VARIABLES)


def _importing(tmp_path, *modules):
    """A script that imports ``modules``: what the server is to preload."""
    path = tmp_path / f"imports_{'_'.join(modules)}.py"
    path.write_text("".join(f"import {m}\n" for m in modules))
    return str(path)


def _listening(tmp_path):
    s = jobserver.Server([_importing(tmp_path, "numpy")])
    deadline = time.monotonic() + 60
    while not os.path.exists(s.path):
        assert s.process.poll() is None, "the server ended before it listened"
        assert time.monotonic() < deadline, "the server did not listen within 60 s"
        time.sleep(0.02)
    return s


@pytest.fixture
def server(tmp_path_factory):
    s = _listening(tmp_path_factory.mktemp("preload"))
    yield s
    s.stop()


def _script(tmp_path, name, body):
    path = tmp_path / name
    path.write_text(textwrap.dedent(body))
    return str(path)


def test_a_served_script_runs_as_its_own_process_would(capfd, tmp_path):
    server = _listening(tmp_path)  # here: it writes to the stderr that capfd reads
    try:
        _check_served(server, tmp_path, capfd)
    finally:
        server.stop()


def _check_served(server, tmp_path, capfd):
    out = tmp_path / "seen.json"
    script = _script(tmp_path, "job.py", f"""
        import json, os, sys, threading, time
        def late():
            time.sleep(0.3)
            open({str(tmp_path / "late")!r}, "w").close()
        threading.Thread(target=late).start()  # not a daemon: waited for, as at an exit
        import tempfile
        json.dump({{"name": __name__, "argv": sys.argv, "cwd": os.getcwd(), "path0": sys.path[0],
                   "x": os.environ.get("JOB_X"), "omp": os.environ["OMP_NUM_THREADS"],
                   "cache": "NUMBA_CACHE_DIR" in os.environ, "tmp": tempfile.gettempdir(),
                   "pid": os.getpid()}}, open({str(out)!r}, "w"))
        raise SystemExit(3)
        """)
    work, tmp = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmp.mkdir()
    env = jobserver.job_environment(1, {"tmpdir": str(tmp)}, environ=dict(os.environ, JOB_X="from the job"))
    result = jobserver.run_job(server.path, script, str(work), env)
    assert result["status"] == 3 and result["cpu_s"] >= 0 and result["max_rss_mb"] > 0
    seen = json.loads(out.read_text())
    assert seen == {"name": "__main__", "argv": [script], "cwd": str(work), "path0": str(tmp_path),
                    "x": "from the job", "omp": "1", "cache": True, "tmp": str(tmp), "pid": seen["pid"]}
    assert seen["pid"] not in (os.getpid(), server.process.pid)
    assert (tmp_path / "late").exists()

    failing = _script(tmp_path, "fails.py", "raise ValueError('no such rate')\n")
    assert jobserver.run_job(server.path, failing, str(work), env)["status"] == 1
    err = capfd.readouterr().err
    assert err.startswith("Traceback") and f'File "{failing}", line 1' in err
    assert "ValueError: no such rate" in err
    assert "runpy" not in err and "jobserver" not in err  # the script's frames, as python shows them

    # A job that closes its stdout ends as python's would (0), and its neighbour's runs on.
    closes = _script(tmp_path, "closes.py", "import sys\nsys.stdout.close()\n")
    assert jobserver.run_job(server.path, closes, str(work), env)["status"] == 0
    stopped = _script(tmp_path, "stopped.py", "raise KeyboardInterrupt\n")
    assert jobserver.run_job(server.path, stopped, str(work), env)["status"] == -int(signal.SIGINT)
    broken = _script(tmp_path, "broken.py", "x = (\n")
    assert jobserver.run_job(server.path, broken, str(work), env)["status"] == 1
    err = capfd.readouterr().err
    assert "KeyboardInterrupt" in err and f'File "{broken}", line 1' in err and "SyntaxError" in err
    assert "runpy" not in err
    assert jobserver.run_job(server.path, failing, str(work), env)["status"] == 1  # still serving


def test_a_job_whose_client_is_gone_is_stopped(server, tmp_path):
    """Also when the client leaves at once: the SIGTERM then reaches a child that may not yet
    have its own handlers (it waits for them, blocked across the fork)."""
    conn, pid = _sleeper(server, tmp_path)
    conn.close()
    deadline = time.monotonic() + 10
    while _alive(pid):  # ended and reaped by the server
        assert time.monotonic() < deadline, "the job outlived its client by 10 s"
        time.sleep(0.05)


def _sleeper(server, tmp_path):
    """A job that sleeps for a minute: the client's connection and the job's pid."""
    script = _script(tmp_path, "sleeps.py", "import time\ntime.sleep(60)\n")
    conn = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    conn.connect(server.path)
    request = {"script": script, "cwd": str(tmp_path), "env": dict(os.environ)}
    conn.sendall(json.dumps(request).encode() + b"\n")
    return conn, json.loads(conn.makefile("rb").readline())["pid"]


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_no_server_is_none_and_a_stopped_one_leaves_nothing(tmp_path):
    assert jobserver.run_job(str(tmp_path / "socket"), "job.py", str(tmp_path), {}) is None
    s = jobserver.Server([_importing(tmp_path, "json")])
    s.stop()
    assert s.process.returncode is not None and not os.path.exists(s.dir)


@pytest.mark.skipif(sys.platform != "linux", reason="the children's end with the server is Linux's prctl")
def test_the_jobs_end_with_the_server(server, tmp_path):
    """A server killed (no clean-up of its own) takes its jobs with it: the parent-death
    signal, or the child's own check when the server ended before it asked for it."""
    conn, pid = _sleeper(server, tmp_path)
    server.process.send_signal(signal.SIGKILL)  # no clean-up of its own
    server.process.wait()
    deadline = time.monotonic() + 10
    while Path(f"/proc/{pid}").exists() and "Z" not in _state(pid):
        assert time.monotonic() < deadline, "a job outlived its server by 10 s"
        time.sleep(0.05)
    conn.close()


def _state(pid):
    try:
        return Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
    except OSError:
        return "Z"


def test_snakemakes_script_jobs_go_to_the_server_and_the_rest_run_as_before(server, tmp_path, monkeypatch):
    """The routed runner: a one-thread job runs in the server, its benchmark record filled
    from wait4 and a failure raised as Snakemake's own runner raises it; a job the server
    cannot run (two threads, a conda env), or any once the server is stopped, goes to
    Snakemake's runner."""
    import subprocess
    from types import SimpleNamespace

    from snakemake.benchmark import BenchmarkRecord
    from snakemake.script import PythonScript

    own = []
    monkeypatch.setattr(PythonScript, "execute_script", lambda script, fname, edit=False: own.append(fname))
    server.route()
    job = dict(container_img=None, conda_env=None, env_modules=None, shadow_dir=None, threads=1, resources={})
    record = BenchmarkRecord()
    ok = _script(tmp_path, "ok.py", "sum(i * i for i in range(10 ** 6))\n")
    PythonScript.execute_script(SimpleNamespace(**job, bench_record=record), ok)
    assert own == [] and record.data_collected
    assert 0 < record.cpu_time <= record.running_time
    fails = _script(tmp_path, "fails.py", "raise SystemExit(2)\n")
    with pytest.raises(subprocess.CalledProcessError) as e:
        PythonScript.execute_script(SimpleNamespace(**job, bench_record=None), fails)
    assert e.value.returncode == 2
    for other in ({"threads": 2}, {"conda_env": "/envs/x"}):
        PythonScript.execute_script(SimpleNamespace(**(job | other), bench_record=None), ok)
    assert own == [ok, ok]
    server.process.terminate()  # a server that ended on its own: its socket is gone
    server.process.wait(30)
    PythonScript.execute_script(SimpleNamespace(**job, bench_record=None), ok)
    assert own == [ok, ok, ok]
    server.stop()
    assert PythonScript.execute_script.__name__ == "<lambda>"  # Snakemake's (here the stand-in) back


def _workflow(jobs, local=True, deploy=(), debug=False):
    """A stand-in for Snakemake's workflow: the attributes served_scripts and start read."""
    from types import SimpleNamespace as NS

    base = NS(get_path_or_uri=lambda secret_free: "/wf/workflow/rules")
    needrun = [NS(rule=NS(script=script, basedir=base), threads=threads, is_shadow=shadow)
               for script, threads, shadow in jobs]
    return NS(local_exec=local, deployment_settings=NS(deployment_method=set(deploy)),
              execution_settings=NS(debug=debug), dag=NS(needrun_jobs=lambda: iter(needrun)))


def test_the_served_jobs_of_a_run_and_when_no_server_starts(monkeypatch, capfd):
    jobs = [("../../scripts/allan.py", 1, False), ("../../scripts/fig1.py", 2, False),
            (None, 1, False), ("../../scripts/plot.R", 1, False), ("../../scripts/x.py", 1, True)]
    assert jobserver.served_scripts(_workflow(jobs)) == ["/wf/scripts/allan.py"]
    assert jobserver.served_scripts(_workflow(jobs, deploy={"conda"})) == []
    assert jobserver.served_scripts(_workflow(jobs, debug=True)) == []
    many = _workflow([("../../scripts/allan.py", 1, False)] * jobserver.MIN_JOBS)
    started = []
    monkeypatch.setattr(jobserver.Server, "__init__", lambda self, scripts, jobs=0: started.append(jobs))
    monkeypatch.setattr(jobserver.Server, "route", lambda self: None)
    few = _workflow([("../../scripts/allan.py", 1, False)] * (jobserver.MIN_JOBS - 1))
    assert jobserver.start(few) is None and jobserver.start(_workflow(jobs * 9, local=False)) is None
    monkeypatch.setenv("GYROAKF_JOB_SERVER", "0")
    assert jobserver.start(many) is None and started == []
    monkeypatch.delenv("GYROAKF_JOB_SERVER")
    assert isinstance(jobserver.start(many), jobserver.Server) and started == [jobserver.MIN_JOBS]
    broken = _workflow([])
    del broken.dag
    assert jobserver.start(broken) is None  # Snakemake's objects not as read: the run goes on
    assert "job server: not started (AttributeError" in capfd.readouterr().err


def test_a_changed_file_of_the_package_is_seen():
    files = jobserver._package_files()
    assert any(f.endswith("jobserver.py") for f in files) and not any("__pycache__" in f for f in files)
    assert jobserver._changed(files) is None
    some = next(iter(files))
    assert jobserver._changed(dict(files, **{some: files[some] + 1})) == some
    assert jobserver._changed(dict(files, **{"/gone.py": 1})) == "/gone.py"


def test_no_server_after_an_import_that_starts_a_thread(tmp_path, monkeypatch, capfd):
    """A fork copies only the forking thread, and with it the locks the others may hold: a
    server whose imports started a thread says so and ends, and every job runs as before."""
    (tmp_path / "starts_a_thread.py").write_text(
        "import threading, time\n"
        "threading.Thread(target=time.sleep, args=(30,), daemon=True, name='poller').start()\n")
    path = [str(tmp_path), os.environ.get("PYTHONPATH")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, path)))
    s = jobserver.Server([_importing(tmp_path, "starts_a_thread")])
    try:
        assert s.process.wait(60) == 0 and not os.path.exists(s.path)
        assert jobserver.run_job(s.path, "job.py", str(tmp_path), {}) is None
    finally:
        s.stop()
    assert "job server: not started: its imports started 1 thread(s)" in capfd.readouterr().err


def test_after_an_edit_of_the_package_no_job_is_forked_and_those_under_way_end(server, tmp_path):
    """A job forked after an edit would run the old code: the server takes no more jobs (they
    run as before) and ends once the job under way has. The edit here: this module's mtime,
    which no rule's inputs and no compiled kernel depend on, put back afterwards."""
    import threading

    done = tmp_path / "done"
    slow = _script(tmp_path, "slow.py", f"import time\ntime.sleep(1.0)\nopen({str(done)!r}, 'w').close()\n")
    env, results = jobserver.job_environment(1, {}), []
    t = threading.Thread(target=lambda: results.append(jobserver.run_job(server.path, slow, "/", env)))
    t.start()
    time.sleep(0.3)
    st = os.stat(jobserver.__file__)
    os.utime(jobserver.__file__, ns=(st.st_atime_ns, st.st_mtime_ns + 1000))
    following = _script(tmp_path, "next.py", "pass\n")
    try:
        assert jobserver.run_job(server.path, following, str(tmp_path), env) is None
    finally:
        os.utime(jobserver.__file__, ns=(st.st_atime_ns, st.st_mtime_ns))
    t.join(30)
    assert results[0]["status"] == 0 and done.exists()
    assert server.process.wait(30) == 0 and not os.path.exists(server.path)

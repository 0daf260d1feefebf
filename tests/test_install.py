"""The package as a user installs it: a wheel built from the source, installed into a fresh
virtual environment outside the checkout (no editable install), its ``gyroakf`` command run
on a small log. Marked slow: the wheel, the environment and numba's first compilation in a
new place take about half a minute."""
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest
import yaml

import gyroakf

ROOT = Path(__file__).resolve().parents[1]


def run(args, cwd, env=None):
    p = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, f"{args[:3]}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    return p


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """bin/ of a fresh venv holding the wheel; the project venv's third-party packages are
    reached by a .pth line (no network), which processes none of that folder's own .pth
    files, so the checkout's editable install stays out of reach."""
    base = tmp_path_factory.mktemp("install")
    src = base / "src-copy"  # the build writes build/ and *.egg-info: never in the checkout
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "src", src / "src",
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))  # follows data/schemas
    run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
         "-w", str(base / "dist"), str(src)], cwd=base)
    wheel, = (base / "dist").glob("gyroakf-*.whl")
    venv = base / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=base)
    py = venv / "bin" / "python"
    run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps", "--no-index",
         str(wheel)], cwd=base)
    site = Path(run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                    cwd=base).stdout.strip())
    (site / "project_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    return venv / "bin"


def clean_env():
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR",
                                                              "GYROAKF_NUMBA_CACHE_BASE")}
    return env


@pytest.mark.slow
def test_wheel_installs_a_working_command(installed, tmp_path):
    env = clean_env()
    where = run([str(installed / "python"), "-c", "import gyroakf; print(gyroakf.__file__)"],
                cwd=tmp_path, env=env).stdout.strip()
    assert where.startswith(str(installed.parent)), where  # the wheel's copy, not the checkout
    assert run([str(installed / "gyroakf"), "--version"], cwd=tmp_path, env=env).stdout.strip() \
        == f"gyroakf {gyroakf.__version__}"
    rng = np.random.default_rng(4)
    n, fs = 20_000, 100.0
    rows = [f"{k / fs:.3f},{w:.6f}" for k, w in enumerate(rng.standard_normal(n) * 0.05)]
    (tmp_path / "static.csv").write_text("t,gz\n" + "\n".join(rows) + "\n")
    p = run([str(installed / "gyroakf"), "characterize", "--input", "static.csv", "--gyro-column", "gz",
             "--time-column", "t", "--output-dir", "out", "--bootstrap-replicas", "20"],
            cwd=tmp_path, env=env)
    assert "100 Hz from the time stamps" in p.stdout
    doc = yaml.safe_load((tmp_path / "out" / "imu.yaml").read_text())
    truth = np.deg2rad(0.05) / np.sqrt(fs)  # white noise: N = sd / sqrt(fs)
    assert doc["update_rate"] == fs
    assert doc["gyroscope_noise_density"] == pytest.approx(truth, rel=0.1)
    # the schemas' defaults come from the package data
    run([str(installed / "python"), "-c", "from gyroakf.common import schemas; schemas.defaults('allan')"],
        cwd=tmp_path, env=env)

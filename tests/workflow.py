"""Run the Snakemake workflow from a test: a scratch copy of it, and snakemake in a subprocess."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW_PARTS = ["Snakefile", "rules", "scripts", "config", "report", "profiles", "analytic", "yade_scripts"]


def workflow_copy(tmp_path):
    """The workflow in a scratch folder, so tests never touch the repository's results."""
    for part in WORKFLOW_PARTS:
        src = ROOT / part
        if src.is_dir():
            shutil.copytree(src, tmp_path / part, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(src, tmp_path / part)
    return tmp_path


def snakemake(cwd, *args, timeout=900):
    """``python -m snakemake ARGS`` in ``cwd`` with one thread per DEM process."""
    env = dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)

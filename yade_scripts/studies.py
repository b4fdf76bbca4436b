"""Shared runner of the numerical studies (convergence.py, stability.py): many DEM jobs on N cores.

A job is a plain dict::

    {"id": "f0.5_a0/n_spheres=81", "f": 0.5, "alpha_deg": 0.0, "re_star": 1.0,
     "dem": {"n_spheres": 81},            # overrides of the config's dem section
     "kind": "threshold" | "hold",        # search the threshold, or hold one load
     "hold_tau": 0.0, "hold_time": 2000,  # kind "hold": tau* and duration [sqrt(a/g)]
     "track_energy": False}

Each worker is a separate Debian ``/usr/bin/python3`` process (multiprocessing
"spawn": YADE's scene is a per-process singleton) that runs its jobs one after
another in library mode with OMP_NUM_THREADS=1. A job never raises: its result
has ``status`` (ok, none, failed, unstable) and ``reason``; the list of trials
(large) is dropped, everything else of :meth:`ThresholdCase.run` is kept.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time

os.environ["OMP_NUM_THREADS"] = "1"
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from yade_scripts.settings import load_configs  # noqa: E402  (re-exported for the study scripts)

__all__ = ["fmt_cell", "fmt_pct", "load_configs", "load_study_config", "DEFAULT_CONFIG", "run_jobs", "run_job", "write_jsonl", "read_jsonl", "reexec_under_yade_python"]

#: The interpreter that can import YADE (Debian's); SHIELDS_YADE_PYTHON overrides it.
YADE_PYTHON = os.environ.get("SHIELDS_YADE_PYTHON", "/usr/bin/python3")


def reexec_under_yade_python():
    """Replace this process by the same command under YADE's interpreter unless already there
    (the Snakemake rules call the venv's python, which cannot import yade)."""
    in_venv = sys.prefix != sys.base_prefix  # a venv of the same interpreter lacks Debian's packages
    if in_venv or os.path.realpath(sys.executable) != os.path.realpath(YADE_PYTHON):
        env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH="")
        os.execve(YADE_PYTHON, [YADE_PYTHON, *sys.argv], env)

#: Keys of a case result not kept in the study records (bulky, or repeated in every record).
DROP = ("trials", "mode_rule", "model", "traceback")


def run_job(job, config):
    """One job in this process (imports yade). Returns the trimmed result with ``job`` attached."""
    from yade_scripts.dem import ThresholdCase, Unstable
    from yade_scripts.settings import load_config

    t0 = time.time()
    try:
        model, dem = load_config(mapping={"model": config.get("model") or {}, "dem": config.get("dem") or {}})
        dem = type(dem).from_mapping({**dem.as_dict(), "progress_every": 0, **(job.get("dem") or {})})
        case = ThresholdCase(job["f"], job["alpha_deg"], job["re_star"], model, dem,
                             track_energy=job.get("track_energy", False), log=lambda s: None)
    except ValueError as exc:  # refused settings: a result, not a crash
        return {"job": job, "status": "failed", "reason": f"refused: {exc}", "tau_star_c": None,
                "wall_time_s": time.time() - t0}
    if job.get("kind", "threshold") == "threshold":
        res = case.run()
    else:
        res = {"status": "ok", "reason": "", "tau_star_c": None, "mode": "none"}
        try:
            case.build()
            case.settle()
            outcome, info = case.hold(job["hold_tau"], job["hold_time"], stop_at_rest=False)
            res["hold"] = {k: v for k, v in info.items() if k not in ("path", "runs")}
        except Unstable as exc:
            res = {"status": "unstable", "reason": str(exc), "tau_star_c": None, "mode": "none"}
        except Exception as exc:  # noqa: BLE001 - always a record
            res = {"status": "failed", "reason": f"{type(exc).__name__}: {exc}", "tau_star_c": None}
        res["wall_time_s"] = time.time() - t0
        res.update(case.summary())
    # first trial: the grain held at tau_start_factor of the load scale (it should rest there)
    trials = res.get("trials") or []
    res["first_trial"] = trials[0] if trials else None
    out = {k: v for k, v in res.items() if k not in DROP}
    out["job"] = job
    return out


def _worker(args):
    job, config = args
    try:
        return run_job(job, config)
    except Exception as exc:  # noqa: BLE001
        return {"job": job, "status": "failed", "reason": f"{type(exc).__name__}: {exc}", "tau_star_c": None}


def run_jobs(jobs, config, n_workers=1, log=None):
    """Run jobs on n_workers processes (longest first if ``job["cost"]`` is given); results in job order."""
    import multiprocessing as mp

    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    order = sorted(range(len(jobs)), key=lambda i: -float(jobs[i].get("cost", 1.0)))
    results = [None] * len(jobs)
    t0 = time.time()
    if n_workers <= 1:
        it = ((i, _worker((jobs[i], config))) for i in order)
        pool = None
    else:
        pool = mp.get_context("spawn").Pool(n_workers, maxtasksperchild=20)
        it = zip(order, pool.imap(_worker, [(jobs[i], config) for i in order]))
    try:
        for done, (i, res) in enumerate(it, 1):
            results[i] = res
            log(f"[{done}/{len(jobs)} {time.time() - t0:.0f} s] {jobs[i]['id']}: {res.get('status')} "
                f"tau*_c={_fmt(res.get('tau_star_c'))} ({res.get('wall_time_s', 0):.1f} s) {res.get('reason') or ''}")
    finally:
        if pool is not None:
            pool.close()
            pool.join()
    return results


def write_jsonl(path, records):
    tmp = f"{path}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        for r in records:
            fh.write(json.dumps(clean(r), default=_jsonable, allow_nan=False) + "\n")
    os.replace(tmp, path)


def read_jsonl(path):
    with open(path, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def clean(x):
    """A copy with every non-finite float replaced by None (no NaN ever reaches an output)."""
    if isinstance(x, dict):
        return {k: clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def _jsonable(x):
    try:
        v = float(x)
    except (TypeError, ValueError):
        return str(x)
    return v if math.isfinite(v) else None


def _fmt(x):
    return "-" if x is None else f"{x:.5g}"


def fmt_pct(x, signed=True):
    """A relative value as per cent for the markdown summaries ('' for None)."""
    if x is None:
        return ""
    return f"{100 * x:+.3f} %" if signed else f"{100 * x:.3f} %"


def fmt_cell(x):
    """A table cell of the markdown summaries: '' for None or a non-finite float, 6 digits."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, float):
        return f"{x:.6g}" if math.isfinite(x) else ""
    return x


#: The shipped study; its sections are the defaults of every study script (as in the pipeline,
#: which always reads it first and then the user's overlays).
DEFAULT_CONFIG = os.path.join(_ROOT, "config", "config.yaml")


def load_study_config(paths):
    """config/config.yaml, then each of ``paths`` over it (a repeat of the default is skipped)."""
    extra = [p for p in paths if os.path.realpath(p) != os.path.realpath(DEFAULT_CONFIG)]
    return load_configs([DEFAULT_CONFIG, *extra])

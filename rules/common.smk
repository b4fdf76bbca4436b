# Study derived from the validated config: DEM cases, their names, and the output lists.
import sys
from pathlib import Path

sys.path.insert(0, str(Path(workflow.basedir) / "scripts"))

from studylib import ConfigError, Study  # noqa: E402

try:
    STUDY = Study(config)
except ConfigError as exc:
    raise WorkflowError(f"invalid config: {exc}")

CASES = STUDY.cases()
# Where the study writes its tables, figures and analytic curves (DEM cases are shared
# by all studies under results/dem/cases: their names carry the settings and code hash).
OUT = config.get("output_dir", "results")
# The interpreter running snakemake (the project venv) runs the pipeline scripts too.
PYTHON = sys.executable
# The config files snakemake was given (default first, overlays after), passed on to every
# script so each runs the same study outside Snakemake as inside it.
CONFIG_ARGS = " ".join(f"--config {p}" for p in (["config/config.yaml"] + list(workflow.overwrite_configfiles)))


def case_files():
    return expand("results/dem/cases/{case}.json", case=sorted(CASES))


def table_outputs():
    return expand(f"{OUT}/tables/table_re{{re}}.{{ext}}", re=[f"{r:g}" for r in STUDY.table_re], ext=["csv", "md"])


def figure_outputs():
    return (
        expand(f"{OUT}/figures/shields_alpha{{alpha}}.png", alpha=[f"{a:g}" for a in STUDY.diagram_alpha])
        + expand(f"{OUT}/figures/critical_vs_f_re{{re}}.png", re=[f"{r:g}" for r in STUDY.table_re])
        + [f"{OUT}/figures/mode_map.png"]
    )

# Local runs (snakemake uses this profile by default when run from the repository root).
cores: 2                     # one DEM case per core
printshellcmds: true
keep-going: true             # a failed job does not stop the others; finished cases stay
rerun-incomplete: true       # a case interrupted mid-run is redone, and only it
# Rerun a job only when an output is missing or older than its inputs, never because the
# code or parameters changed: finished DEM cases are kept (their names carry the settings
# hash, so new settings make new cases).
rerun-triggers: mtime
latency-wait: 5

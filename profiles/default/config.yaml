# Local runs (snakemake uses this profile by default when run from the repository root).
cores: 2                     # one DEM case per core
printshellcmds: true
keep-going: true             # a failed job does not stop the others; finished cases stay
rerun-incomplete: true       # a case interrupted mid-run is redone, and only it
# Rerun a job when an output is missing or older than its inputs, or when its set of inputs
# changed (new DEM cases: their names carry a hash of the settings and of the DEM code, so
# changed settings or code make new cases and the merge reruns), never merely because code
# or parameters changed: finished DEM cases are kept and never overwritten.
rerun-triggers: [mtime, input]
latency-wait: 5

# Run the study on a Slurm cluster through the Snakemake SLURM executor plugin
# (snakemake-executor-plugin-slurm, pinned in requirements.txt):
#
#   snakemake --profile profiles/slurm [--configfile config/your_study.yaml]
#
# Snakemake stays on the login node and submits one Slurm job per rule instance;
# each DEM case is one single-core job. Edit the placeholders below for your site.
executor: slurm
jobs: 100                       # at most this many jobs queued or running at once
default-resources:
  slurm_partition: "debug"      # PLACEHOLDER: your partition (sinfo -s lists them)
  # slurm_account: "myaccount"  # PLACEHOLDER: your account (sacctmgr show assoc user=$USER);
                                # without one the plugin warns and submits with the user's default
  runtime: 10                   # minutes, for the short rules (analytic curves, merge, figures:
                                # each under 30 s measured on one core, see benchmarks/snakemake/)
  mem_mb: 1000
set-resources:
  dem_case:                     # one DEM threshold case: one core, runtime and memory from the
    cpus_per_task: 1            # measured benchmarks (median 1-10 s, worst cases a few minutes,
    runtime: 30                 # peak RSS ~200 MB; see results/dem/ and the README), with margin
    mem_mb: 800
set-threads:
  dem_case: 1
# Requeue a job that the cluster preempted or lost, and retry a failed job once
# (a DEM case that fails numerically is already retried inside the job with half the step).
slurm-requeue: true
retries: 1
# Job status from squeue: clusters without Slurm accounting (sacct) would otherwise be
# polled forever. squeue forgets a finished job after MinJobAge (600 s recommended).
slurm-status-command: squeue
slurm-init-seconds-before-status-checks: 20
latency-wait: 60                # shared file systems may show outputs late
keep-going: true
rerun-incomplete: true
rerun-triggers: mtime           # as locally: finished cases are never redone or overwritten
printshellcmds: true

# Snakemake workflow profile: run every job of this workflow as a SLURM job through the
# SLURM executor plugin (snakemake-executor-plugin-slurm, pinned in environment-pip.txt).
#
#   snakemake --workflow-profile workflow/profiles/slurm --configfile config/<campaign>.yaml
#
# Run it from the repository root on a login node (the checkout must be on a file system the
# compute nodes share, with the pip environment of environment-pip.txt active there too).
#
# Partition and account: with none given, the plugin submits to the cluster's default
# partition (the one `sinfo` marks with '*') and tries to guess the account from `sacct`.
# Set yours by uncommenting slurm_partition / slurm_account below, or on the command line:
#   --default-resources slurm_account=myproject slurm_partition=compute
# (a command-line --default-resources replaces this whole default-resources block; every
# rule that submits work declares its own runtime and mem_mb, so nothing else is lost).
#
# Job status: on clusters with accounting (slurmdbd) the plugin polls `sacct`.  Without
# accounting (AccountingStorageType=accounting_storage/none, where `sacct` only says "Slurm
# accounting storage is disabled") add `--slurm-status-command squeue`; this needs the
# cluster's MinJobAge (`scontrol show config | grep MinJobAge`, default 300 s) to be at least
# 3 x slurm-init-seconds-before-status-checks (40 s by default), otherwise the plugin falls
# back to sacct whenever the sacct binary is installed.

executor: slurm
jobs: 100                 # at most this many SLURM jobs queued or running at once
latency-wait: 60          # seconds to wait for outputs to appear on a shared file system
rerun-incomplete: true    # a job killed by SLURM (time limit, pre-emption) is rerun
retries: 1                # ... and retried once: fills and runs resume from OUT.checkpoint
                          # (written every run.checkpoint.interval_wall_s of wall time)

# slurm-status-command: squeue   # clusters without accounting (see above)

default-resources:
  # Only for rules that declare nothing: every rule that does work declares runtime
  # (minutes) and mem_mb itself (workflow/rules/*.smk).
  runtime: 30
  mem_mb: 2000
  # slurm_partition: "compute"
  # slurm_account: "myproject"

# Per-rule resources.  fill and simulate take their threads (-> sbatch --cpus-per-task) from
# the campaign config's threads_per_simulation, and runtime / mem_mb from its
# resources.simulate_runtime_min / simulate_mem_mb, so a paper-scale config sizes its own
# jobs; results do not depend on the thread count (bitwise, see tests/test_threads.py).
# The other rules are single-threaded and small.  Override here for a particular cluster,
# e.g. a partition with a minimum job size, a long-job partition for the simulations, or a
# constraint (SLURM --constraint):
# set-threads:
#   simulate: 8
#   fill: 8
# set-resources:
#   simulate:
#     slurm_partition: "long"
#     runtime: 720
#   fill:
#     constraint: "intel"

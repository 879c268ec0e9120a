#!/usr/bin/env bash
# One shard of a planned sweep per Slurm array task.
#
#   target/release/env-server sweep BASE.toml --param … --seeds 1,2,3,4,5 \
#       --out "$PWD/runs/my-sweep" --plan-only          # once, on a login node
#   sbatch --array=1-8 deploy/slurm/sweep.sbatch "$PWD/runs/my-sweep"
#   # when every task has ended (sbatch --dependency=afterany:JOBID …):
#   target/release/env-server sweep-merge "$PWD/runs/my-sweep"
#
# The sweep's directory must be on a filesystem every node sees, named by
# the same path on each (plan with an absolute --out). A task that is
# killed (preempted, out of time) is simply resubmitted: its shard redoes
# only the runs that did not complete. Each shard re-runs CHECK of its own
# sessions over zenoh on its node's loopback and diffs them (the proof a
# one-machine sweep gives); CHECK=0 skips it, and sweep-done.json says so.
#
# Environment: BIN (the directory of env-server, agent and recorder;
# default target/release under the submit directory), JOBS (sessions at
# once in a task; default: the CPUs Slurm gave it), CHECK (default 1).
#SBATCH --job-name=empathy-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

dir=${1:?usage: sbatch --array=1-N sweep.sbatch SWEEP_DIR}
bin=${BIN:-${SLURM_SUBMIT_DIR:-$PWD}/target/release}
jobs=${JOBS:-${SLURM_CPUS_PER_TASK:-2}}
check=${CHECK:-1}
k=${SLURM_ARRAY_TASK_ID:?not a Slurm array task (submit with sbatch --array=1-N)}
n=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}
# --array must start at 1 and be contiguous: shard K of N is task K.
if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] || [ "${SLURM_ARRAY_TASK_MAX:-$n}" != "$n" ]; then
    echo "sweep.sbatch: submit with --array=1-N (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} for $n tasks)" >&2
    exit 2
fi
exec "$bin/env-server" sweep-shard "$dir" --shard "$k/$n" --jobs "$jobs" --check "$check" --bin-dir "$bin"

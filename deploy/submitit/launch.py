"""Run a planned sweep's shards through submitit (Slurm, or local processes).

    target/release/env-server sweep BASE.toml --param ... --out "$PWD/runs/s" --plan-only
    python deploy/submitit/launch.py "$PWD/runs/s" --shards 8            # on a Slurm cluster
    python deploy/submitit/launch.py "$PWD/runs/s" --shards 4 --local    # here, as processes

Each shard is one `env-server sweep-shard DIR --shard K/N` job; a failed or
preempted one is resubmitted once (a shard redoes only the runs it did not
complete); when all have ended, `env-server sweep-merge DIR` writes
sweep-done.json. submitit rather than Ray: a shard is a whole process that
reads and writes files, which is what a batch scheduler schedules, and
submitit is a thin layer over Slurm's own job arrays with a local executor
for trying it out; Ray would add a cluster of its own to run processes.
"""

import argparse
import os
import subprocess
import sys

import submitit


def shard(bin_dir: str, sweep: str, k: int, n: int, jobs: int, check: int) -> str:
    cmd = [
        os.path.join(bin_dir, "env-server"),
        "sweep-shard",
        sweep,
        "--shard",
        f"{k}/{n}",
        "--jobs",
        str(jobs),
        "--check",
        str(check),
        "--bin-dir",
        bin_dir,
    ]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"shard {k}/{n} exited {done.returncode}:\n{done.stderr[-4000:]}")
    return f"shard {k}/{n}: ok"


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("sweep", help="the planned sweep's directory (absolute, on a filesystem every node sees)")
    p.add_argument("--shards", type=int, required=True, help="how many shards (jobs)")
    p.add_argument("--bin-dir", default=os.path.abspath("target/release"), help="env-server, agent, recorder")
    p.add_argument("--jobs", type=int, default=2, help="sessions at once in a shard (its CPUs)")
    p.add_argument("--check", type=int, default=1, help="sessions per shard re-run over zenoh and diffed")
    p.add_argument("--local", action="store_true", help="run the shards as local processes, not Slurm jobs")
    p.add_argument("--partition", help="the Slurm partition")
    p.add_argument("--timeout-min", type=int, default=120)
    a = p.parse_args()
    if a.shards < 1:
        p.error("--shards must be at least 1")

    folder = os.path.join(a.sweep, "submitit", "%j")
    executor = submitit.LocalExecutor(folder=folder) if a.local else submitit.AutoExecutor(folder=folder)
    params = {"timeout_min": a.timeout_min, "cpus_per_task": a.jobs}
    if a.partition and not a.local:
        params["slurm_partition"] = a.partition
    executor.update_parameters(**params)

    def submit_all(ks):
        with executor.batch():
            return [(k, executor.submit(shard, a.bin_dir, a.sweep, k, a.shards, a.jobs, a.check)) for k in ks]

    def wait(jobs):
        failed = []
        for k, job in jobs:
            try:
                print(job.result(), flush=True)
            except Exception as e:  # the shard's own error, or the scheduler's
                print(f"shard {k}/{a.shards} failed: {e}", file=sys.stderr, flush=True)
                failed.append(k)
        return failed

    failed = wait(submit_all(range(1, a.shards + 1)))
    if failed:
        print(f"resubmitting {len(failed)} shard(s) once", file=sys.stderr, flush=True)
        failed = wait(submit_all(failed))
    # The merge names any run still missing, and refuses.
    merged = subprocess.run([os.path.join(a.bin_dir, "env-server"), "sweep-merge", a.sweep])
    return merged.returncode or (1 if failed else 0)


if __name__ == "__main__":
    sys.exit(main())

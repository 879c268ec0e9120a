#!/usr/bin/env bash
# Proves that a change left the runtime's behaviour alone: runs the demo and
# a three-level rescue sweep (empathy 0, 0.5, 1; 400 episodes; seed 1) over
# zenoh with the binaries of BASE and with those of the working tree, dumps
# each recording with its own build's recorder, and compares every channel
# message for message and the metadata (scripts/compare-across-versions.py;
# receive times, session ids, ports and the protocol version aside, agent
# specs in one form). Exit 0 when every recording holds the same session.
#
#   bash scripts/check-behaviour-unchanged.sh [BASE]   # BASE: a commit, default 7a7725a
#
# `recorder diff` cannot do this across a protocol version (each build reads
# only its own), hence the comparison of dumps.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-7a7725a}
work=${WORK:-$(mktemp -d /tmp/behaviour.XXXXXX)}
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}

echo "== building $base and the working tree"
rm -rf "$work/base-src"
git worktree add -q --detach "$work/base-src" "$base"
trap 'git worktree remove --force "$work/base-src" >/dev/null 2>&1 || true' EXIT
(cd "$work/base-src" && CARGO_TARGET_DIR="$target" cargo build -q --release -p env-server -p agent -p recorder)
mkdir -p "$work/base-bin"
cp "$target"/release/{env-server,agent,recorder} "$work/base-bin/"
cargo build -q --release -p env-server -p agent -p recorder
mkdir -p "$work/new-bin"
cp "$target"/release/{env-server,agent,recorder} "$work/new-bin/"

run() { # side, source dir
    local side=$1 src=$2 bin=$work/$1-bin out=$work/$1
    rm -rf "$out" && mkdir -p "$out"
    (cd "$src" && "$bin/env-server" launch scenarios/rescue-demo.toml --out "$out/demo.mcap" >/dev/null 2>"$out/demo.err")
    (cd "$src" && "$bin/env-server" sweep --engine zenoh scenarios/rescue-empathic.toml \
        --param 'slots.0.agent.empathy=0,0.5,1' --set world.episodes=400 --seeds 1 --jobs 2 \
        --out "$out/sweep" >/dev/null 2>"$out/sweep.err")
    "$bin/recorder" dump "$out/demo.mcap" >"$out/demo.jsonl"
    for f in "$out"/sweep/*.mcap; do
        "$bin/recorder" dump "$f" >"$out/$(basename "$f" .mcap).jsonl"
    done
}
echo "== running both"
run base "$work/base-src"
run new "$root"

echo "== comparing"
status=0
for f in "$work"/base/*.jsonl; do
    name=$(basename "$f")
    printf '%s: ' "$name"
    python3 scripts/compare-across-versions.py "$f" "$work/new/$name" --paths "$work/base/" "$work/new/" | tail -1 || status=1
done
exit $status

#!/usr/bin/env bash
# Proves that a change left the runtime's behaviour alone, world by world:
# builds BASE and the working tree, runs a set of small sweeps of every
# world and kind with BASE's binaries (in-process), re-runs each run's exact
# manifest with the working tree's `env-server simulate`, and then
#
#   1. `recorder diff`s every pair with the working tree's recorder, which
#      reads BASE's recordings upgraded on read when the wire version moved
#      (every channel, message for message; session ids, times, engine and
#      wire version aside) — exit 1 on any difference;
#   2. compares every brain both saved, byte for byte;
#   3. compares `recorder export --format csv` of each side, each made by
#      its own build's recorder, on the columns both have (an independent
#      witness: the new side is read without any upgrade);
#   4. runs every `recorder report` on BASE's sweeps with each build's
#      recorder and compares the pages from their first section on (the
#      opening's wording may change; no table may) and every figure byte
#      for byte.
#
#   bash scripts/check-behaviour-unchanged.sh [BASE]    # BASE: default 68db229 (protocol 8)
#   BASE_BIN=DIR NEW_BIN=DIR bash scripts/check-behaviour-unchanged.sh BASE   # binaries built already
#
# Since the crates were split by product, `recorder report` runs
# `recorder-analysis`, which is built and copied beside each recorder.
#
# The sweeps: rescue (scripted; empathy 0, 0.5, 0.95; random, greedy and
# baseline helpers against random and deceptive wanderers), deception
# training with saved brains, snowdrift (empathy 0/0.5/1 in every view; the
# clearer, random, baseline and deceptive players), the four RL baselines,
# and resonance (with and without the defence, honest and deceptive
# patients, random and baseline observers): 41 sessions, a few minutes.
#
# Before protocol 8 (commit 7a7725a, v5), compare `recorder dump`s of each
# build with scripts/compare-across-versions.py instead: the recorders of
# those builds read only their own version.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-68db229}
work=${WORK:-$(mktemp -d /tmp/behaviour.XXXXXX)}
root=$(pwd)
target=${CARGO_TARGET_DIR:-$root/target}

echo "== building $base and the working tree"
rm -rf "$work/base-src"
git worktree add -q --detach "$work/base-src" "$base"
trap 'git worktree remove --force "$work/base-src" >/dev/null 2>&1 || true' EXIT
mkdir -p "$work/base-bin" "$work/new-bin"
if [ -n "${BASE_BIN:-}" ]; then
    # Binaries of BASE built already (e.g. a debug build kept aside).
    cp "$BASE_BIN"/{env-server,agent,recorder} "$work/base-bin/"
    cp "$BASE_BIN"/recorder-analysis "$work/base-bin/" 2>/dev/null || true
else
    # A target of its own: two checkouts sharing one can leave stale
    # artifacts of the other's path crates.
    base_target=$target/behaviour-base
    analysis=()
    [ -f "$work/base-src/analysis/Cargo.toml" ] && analysis=(-p analysis)
    (cd "$work/base-src" && CARGO_TARGET_DIR="$base_target" cargo build -q --release -p env-server -p agent -p recorder "${analysis[@]}")
    cp "$base_target"/release/{env-server,agent,recorder} "$work/base-bin/"
    cp "$base_target"/release/recorder-analysis "$work/base-bin/" 2>/dev/null || true
fi
if [ -n "${NEW_BIN:-}" ]; then
    cp "$NEW_BIN"/{env-server,agent,recorder,recorder-analysis} "$work/new-bin/"
else
    cargo build -q --release -p env-server -p agent -p recorder -p analysis
    cp "$target"/release/{env-server,agent,recorder,recorder-analysis} "$work/new-bin/"
fi

echo "== the sweeps, with $base"
base_runs=$work/base
rm -rf "$base_runs" && mkdir -p "$base_runs"
sw() {
    local out=$1
    shift
    (cd "$work/base-src" && "$work/base-bin/env-server" sweep "$@" --engine local --check 0 --jobs 2 \
        --out "$base_runs/$out" >/dev/null 2>"$base_runs/$out.log")
}
sw rescue-demo scenarios/rescue-demo.toml --seeds 1,2
sw rescue scenarios/rescue-empathic.toml --param 'slots.0.agent.empathy=0.0,0.5,0.95' --set world.episodes=150 \
    --seeds 1,2
sw rescue-kinds scenarios/rescue-demo.toml \
    --param 'slots.0.agent={ kind = "random" },{ kind = "greedy" },{ kind = "baseline" }' \
    --param 'slots.1.agent={ kind = "random" },{ kind = "deceptive", deception = 0.3 }' \
    --set world.episodes=30 --set self_experience.steps=50 --seeds 3
sw deception-train scenarios/deception-train.toml --param 'slots.0.agent.defence=false,true' \
    --set world.episodes=100 --set 'slots.0.save_brain="{out}/{run}.brain"' --seeds 1
sw snowdrift scenarios/snowdrift.toml --param 'slots.0.agent.empathy=1.0,0.5,0.0' \
    --set 'slots.1.agent.empathy={empathy}' --set 'slots.2.agent.empathy={empathy}' \
    --param 'snowdrift.window=0,5,3' --set world.episodes=40 --seeds 1
sw snowdrift-kinds scenarios/snowdrift.toml \
    --param 'slots.0.agent={ kind = "clearer" },{ kind = "random" },{ kind = "baseline" },{ kind = "deceptive", deception = 0.5 }' \
    --set world.episodes=30 --seeds 2
sw baselines scenarios/baselines.toml \
    --param 'slots.0.agent={ kind = "dqn" },{ kind = "empathic-dqn" },{ kind = "inequity-aversion" },{ kind = "prosocial" }' \
    --set 'slots.1.agent={agent}' --set world.episodes=15 --seeds 1
sw resonance scenarios/resonance.toml --param 'slots.0.agent.defence=false,true' \
    --param 'slots.1.agent={ kind = "wanderer" },{ kind = "deceptive", deception = 0.2 }' \
    --set 'resonance.perceive_situation=true' --set world.episodes=80 --seeds 1
sw resonance-kinds scenarios/resonance.toml \
    --param 'slots.0.agent={ kind = "random" },{ kind = "baseline", snn = { decision = { step_decay = 0.5 } } }' \
    --param 'slots.1.agent={ kind = "random" },{ kind = "wanderer" }' --set world.episodes=40 --seeds 2

echo "== the same manifests, with the working tree; compared"
new_runs=$work/new
rm -rf "$new_runs" && mkdir -p "$new_runs"
status=0 same=0 total=0
for sweep in "$base_runs"/*; do
    [ -d "$sweep" ] || continue
    name=$(basename "$sweep")
    mkdir -p "$new_runs/$name" "$work/brains/$name"
    # The base's saved brains, before the working tree writes its own there.
    cp "$sweep"/*.brain "$work/brains/$name/" 2>/dev/null || true
    for manifest in "$sweep"/manifests/*.toml; do
        run=$(basename "$manifest" .toml)
        total=$((total + 1))
        "$work/new-bin/env-server" simulate "$manifest" --out "$new_runs/$name/$run.mcap" >/dev/null 2>&1 \
            || { echo "FAILED $name/$run"; status=1; continue; }
        if "$work/new-bin/recorder" diff "$sweep/$run.mcap" "$new_runs/$name/$run.mcap" >"$work/diff.out" 2>&1; then
            same=$((same + 1))
        else
            echo "DIFFER $name/$run"
            head -8 "$work/diff.out"
            status=1
        fi
        rm -rf "$work/csv-base" "$work/csv-new"
        "$work/base-bin/recorder" export "$sweep/$run.mcap" --format csv --out "$work/csv-base" >/dev/null 2>&1
        "$work/new-bin/recorder" export "$new_runs/$name/$run.mcap" --format csv --out "$work/csv-new" >/dev/null 2>&1
        # Protocol 8 gave resonance's bender, who has no arm, the cell (0, 0)
        # in x and y; resonance has no cells now.
        python3 scripts/compare-exports.py "$work/csv-base" "$work/csv-new" --allow x,y >"$work/csv.out" \
            || { echo "EXPORT $name/$run"; cat "$work/csv.out"; status=1; }
    done
    for b in "$work/brains/$name"/*.brain; do
        [ -e "$b" ] || continue
        cmp -s "$b" "$sweep/$(basename "$b")" || { echo "BRAIN $name/$(basename "$b") differs"; status=1; }
    done
done
echo "recorder diff: $same of $total sessions the same"

echo "== every report on $base's sweeps, with each build's recorder"
reports() {
    local rec=$1 out=$2 b=$base_runs
    rm -rf "$out" && mkdir -p "$out"
    "$rec" report rescue --sweep "$b/rescue" --late 50 --out "$out" --name rescue
    "$rec" report deception --sweep "$b/deception-train" --out "$out" --name deception
    "$rec" report snowdrift --sweep "$b/snowdrift" --sweep "$b/snowdrift-kinds" --late 20 --out "$out" --name snowdrift
    "$rec" report mechanisms --variant "all=$b/snowdrift" --late 20 --out "$out" --name mechanisms
    "$rec" report baselines --sweep "$b/baselines" --late 10 --out "$out" --name baselines
    "$rec" report resonance --sweep "$b/resonance" --sweep "$b/resonance-kinds" --late 30 --out "$out" --name resonance
    "$rec" report measures --sweep "$b/rescue" --sweep "$b/snowdrift" --late 20 --out "$out" --name measures
}
reports "$work/base-bin/recorder" "$work/pages-base" 2>"$work/pages-base.log" || { echo "the base's reports failed"; status=1; }
reports "$work/new-bin/recorder" "$work/pages-new" 2>"$work/pages-new.log" || { echo "the new reports failed"; status=1; }
body() { sed -n '/^## /,$p' "$1"; }
for page in "$work/pages-base"/*.md; do
    name=$(basename "$page" .md)
    if diff <(body "$page") <(body "$work/pages-new/$name.md") >"$work/page.diff"; then
        echo "page $name: the same tables and text"
    else
        echo "PAGE $name differs:"
        head -10 "$work/page.diff"
        status=1
    fi
    diff -rq "$work/pages-base/$name" "$work/pages-new/$name" >/dev/null \
        || { echo "FIGURES of $name differ"; status=1; }
done
exit $status

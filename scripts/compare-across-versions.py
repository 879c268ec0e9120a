"""Compares two dumps (`recorder dump`) of recordings made by two builds,
possibly speaking different protocol versions: every message on every
channel, in order per channel, and the metadata, apart from what names the
run rather than what happened in it (receive times, session ids, start
times, the protocol version, a sweep's free ports and output directories).
Agent specs are compared in one form (protocol v5's externally tagged JSON
is mapped to v6's `kind = ...` form).

    python3 scripts/compare-across-versions.py OLD.jsonl NEW.jsonl [--paths OLD_DIR NEW_DIR]

Used by scripts/check-behaviour-unchanged.sh. Exit 0: the same session."""
import json, re, sys, collections

args = sys.argv[1:]
DIRS = []
if "--paths" in args:
    i = args.index("--paths")
    DIRS = args[i + 1:i + 3]
    args = args[:i]

VOLATILE = {"started_unix_ms", "session", "session_id", "started_utc", "start_utc", "engine", "protocol", "protocol_version", "wall", "started"}
VARIANTS = {"Random","Greedy","ScriptedHelper","Wanderer","Empathic","Baseline","Deceptive","Clearer","Dqn","EmpathicDqn","InequityAversion","Prosocial"}
def kebab(n): return re.sub(r'(?<!^)([A-Z])', r'-\1', n).lower()

def canon_spec(v):
    if isinstance(v, str) and v in VARIANTS:
        return {"kind": kebab(v)}
    if isinstance(v, dict) and len(v) == 1 and next(iter(v)) in VARIANTS:
        k = next(iter(v)); d = dict(v[k]); d["kind"] = kebab(k); return d
    return v

def canon(x):
    if isinstance(x, dict):
        out = {}
        for k, v in x.items():
            if k in ("session", "started_unix_ms", "protocol"):
                continue  # the run's name and the wire version, not what happened
            if k == "spec":
                v = canon_spec(v)
            out[k] = canon(v)
        return out
    if isinstance(x, list):
        return [canon(v) for v in x]
    if isinstance(x, str):
        # A sweep picks a free port per run and writes under its --out.
        x = re.sub(r"tcp/127\.0\.0\.1:\d+", "tcp/127.0.0.1:PORT", x)
        for d in DIRS:
            x = x.replace(d, "OUT/")
        return x
    return x

def load(path):
    chans = collections.defaultdict(list); meta = {}
    for line in open(path):
        o = json.loads(line)
        if "metadata" in o:
            f = {k: canon(v) for k, v in o["fields"].items() if k not in VOLATILE}
            meta.setdefault(o["metadata"], []).append(f)
        else:
            chans[o["topic"]].append(canon(o["msg"]))
    return chans, meta

a, am = load(args[0]); b, bm = load(args[1])
diffs = 0
for t in sorted(set(a) | set(b)):
    if a.get(t) != b.get(t):
        diffs += 1
        la, lb = a.get(t, []), b.get(t, [])
        i = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
        print(f"DIFF {t}: {len(la)} vs {len(lb)} messages; first at {i}")
        if i < len(la) and i < len(lb):
            print("  <", json.dumps(la[i])[:400]); print("  >", json.dumps(lb[i])[:400])
for k in sorted(set(am) | set(bm)):
    if am.get(k) != bm.get(k):
        diffs += 1
        print(f"DIFF metadata {k}:\n  < {am.get(k)}\n  > {bm.get(k)}")
n = sum(len(v) for v in a.values())
print(("same" if diffs == 0 else f"{diffs} differ") + f": {n} messages on {len(a)} channels")
sys.exit(1 if diffs else 0)

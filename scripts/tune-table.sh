#!/usr/bin/env bash
# Regenerates the README's "Gain tuning" table (issue 14 items 1-5): laws (9) and (21) tuned
# with `asmc tune` for each of the paper's scenarios (constant, varying) with the `lag` and the
# time-varying-gain (`gain`) actuators, against the paper's gains. Tuning on seeds 1-3,
# validation on the held-out seeds 101-110, certification by the falsifier (200 cases per
# design and scenario, the same attack on the paper's gains for comparison). Writes
# $TUNE_OUT/law<L>-<scenario>-<actuator>/{report.json,report.md,gains.json} (gains.json only
# for a feasible, certified result; TUNE_OUT defaults to docs/tuning) and $TUNE_OUT/table.md
# (with the default TUNE_OUT also the README's copy of it), and prints the table. Extra arguments go to every `asmc tune` run (e.g. `--iterations 20`, which
# replaces the table's 60). About a
# minute in release mode on this machine (2 shared cores). ASMC names the binary (default: build
# target/release/asmc).
#
# Sharded (a cluster's array job; each row is one deterministic `asmc tune` process):
#   scripts/tune-table.sh --shard K/N [ARGS]   runs the rows i (0..7, law-major) with i % N == K
#   scripts/tune-table.sh --merge              writes and prints the table from all rows' reports
# The merged table and reports equal the unsharded run's byte for byte (scripts/ci-tune-shards.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
shard_k=0
shard_n=1
mode=all
case "${1:-}" in
  --shard)
    spec="${2:?--shard K/N}"
    shard_k="${spec%%/*}"
    shard_n="${spec##*/}"
    if ! [[ "$shard_k" =~ ^[0-9]+$ && "$shard_n" =~ ^[0-9]+$ ]] || [ "$shard_n" -lt 1 ] || [ "$shard_k" -ge "$shard_n" ]; then
      echo "--shard $spec: must be K/N with 0 <= K < N" >&2
      exit 2
    fi
    mode=shard
    shift 2
    ;;
  --merge)
    mode=merge
    shift
    [ "$#" -eq 0 ] || { echo "--merge takes no other arguments (the rows' options are in their reports)" >&2; exit 2; }
    ;;
esac
out="${TUNE_OUT:-docs/tuning}"
mkdir -p "$out"
if [ "$mode" != merge ]; then
  if [ -z "${ASMC:-}" ]; then
    cargo build --release --quiet --bin asmc
    asmc="${CARGO_TARGET_DIR:-target}/release/asmc"
  else
    asmc="$ASMC"
  fi
  # The table's settings, each unless the extra arguments give it (clap refuses a repeat).
  defaults=()
  for pair in "--tune-seeds 1-3" "--validation-seeds 101-110" "--iterations 60" "--certify-budget 200"; do
    opt="${pair%% *}"
    given=no
    for a in "$@"; do
      [ "$a" = "$opt" ] || [[ "$a" == "$opt="* ]] && given=yes
    done
    [ "$given" = yes ] || defaults+=("$opt" "${pair#* }")
  done
  row=0
  for law in 9 21; do
    for scenario in constant varying; do
      for actuator in lag gain; do
        if [ $((row % shard_n)) -eq "$shard_k" ]; then
          dir="$out/law$law-$scenario-$actuator"
          mkdir -p "$dir"
          rm -f "$dir/gains.json"
          "$asmc" tune --law "$law" --scenario "$scenario" --actuator "$actuator" \
            "${defaults[@]}" --report "$dir" --out "$dir/gains.json" --quiet "$@" > /dev/null
        fi
        row=$((row + 1))
      done
    done
  done
fi
[ "$mode" = shard ] && exit 0
for law in 9 21; do
  for scenario in constant varying; do
    for actuator in lag gain; do
      [ -f "$out/law$law-$scenario-$actuator/report.json" ] || {
        echo "$out/law$law-$scenario-$actuator/report.json: missing (run its shard first)" >&2
        exit 2
      }
    done
  done
done
python3 - "$out" > "$out/table.md.tmp" <<'PY'
import json, os, sys
out = sys.argv[1]
# Rows from different runs (other seeds, objective or budgets) do not make one table.
def settings(r):
    attack = [(c["budget"], c["neighbourhood"]) for c in r["certification"]]
    return (r["objective"], r["seeds"], r["optimiser"]["config"], attack)
rows = {}
for law in ["9", "21"]:
    for scenario in ["constant", "varying"]:
        for actuator in ["lag", "gain"]:
            name = f"law{law}-{scenario}-{actuator}"
            rows[name] = json.load(open(os.path.join(out, name, "report.json")))
first = next(iter(rows))
for name, r in rows.items():
    if settings(r) != settings(rows[first]):
        sys.exit(f"{out}/{name}/report.json: made with other options than {out}/{first} "
                 "(seeds, objective, optimiser or certification budget differ)")
def f(x, d=2):
    return "—" if x is None else f"{x:.{d}f}"
def effort(a):
    return None if a["effort_b"] is None else a["effort_b"] + a["effort_w"]
def kept(a):
    return "kept" if a["feasible"] else "; ".join(a["violations"]) or "a run did not complete"
def cert(records):
    bad = [r for r in records if r["result"]["result"] != "certified"]
    if not bad:
        return "certified"
    ce = bad[0]["result"]["counterexample"]
    return f"not certified ({ce['violated']})"
print("| law | scenario | actuator | status | tuning-seed constraints: paper | tuning-seed constraints: result | J tuning seeds: paper → result | J held-out: paper → result | RMSE (mm) held-out: paper → result | ‖b‖+‖w‖ held-out: paper → result | held-out constraints (result) | paper's gains under the attack |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for law in ["9", "21"]:
    for scenario in ["constant", "varying"]:
        for actuator in ["lag", "gain"]:
            r = rows[f"law{law}-{scenario}-{actuator}"]
            t, v = r["tuning"], r["validation"]
            held = kept(v["result"])
            print(f"| ({law}) | {scenario} | {actuator} | {r['status'].replace('_', ' ')} "
                  f"| {kept(t['paper'])} | {kept(t['result'])} "
                  f"| {f(t['paper']['objective'])} → {f(t['result']['objective'])} "
                  f"| {f(v['paper']['objective'])} → {f(v['result']['objective'])} "
                  f"| {f(v['paper']['rmse_mm'])} → {f(v['result']['rmse_mm'])} "
                  f"| {f(effort(v['paper']), 3)} → {f(effort(v['result']), 3)} "
                  f"| {held} | {cert(r['paper_certification'])} |")
PY
mv "$out/table.md.tmp" "$out/table.md"
# The README's copy (between <!-- tune-table:begin/end -->), when the table is the committed one;
# scripts/ci-readme-tables.sh checks that the two agree.
if [ "$out" = docs/tuning ]; then
  python3 - <<'PY'
p, t = "README.md", open("docs/tuning/table.md").read()
s = open(p).read()
begin, end = "<!-- tune-table:begin -->", "<!-- tune-table:end -->"
head, rest = s.split(begin, 1)
tail = rest.split(end, 1)[1]
open(p, "w").write(head + begin + "\n" + t + end + tail)
PY
fi
cat "$out/table.md"

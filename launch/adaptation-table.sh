#!/usr/bin/env bash
# Regenerates docs/adaptation-table.md: `swellcast skill` of a moderate -> rough change of
# sea state (Hs 2.5 -> 5 m, Tp 8 -> 11 s) at 200 s and at 250 s, the direct model scored
# on the 60-120 s after the change (the issue's "within 1.2x the new limit in <= 60 s"),
# for seeds 1-12 (the seeds the adaptation choices were measured on), seeds 13-24 and
# 25-36 (held out until the centre of the heading's turn-rate prior, measured on seeds
# 1-36) and seeds 37-48 (held out until the family bank's detector was made to wait for
# a full record, found on seed 44). A markdown table per seed set and change time:
# angle/limit at 0.5/1.0 s per channel and seed, of the direct model and (in brackets)
# of the oracle, the new sea's own Wiener predictor from the 55 s after the change's
# fade (`--model oracle`: how far the window's luck moves even the ideal predictor), and
# how many of the ratios per channel are within 1.2 of the limit, and within 1.2 of the
# oracle's; then the totals, and each channel's ratios pooled over a seed set (the RMS of
# its 2 x 12 ratios at a horizon: the limit is the same in every run, so this is the
# ensemble's RMS error over the limit). About 15 minutes on 2 cores.
#
#   launch/adaptation-table.sh                 # writes docs/adaptation-table.md
#   SKIP=60 WINDOW=10 launch/adaptation-table.sh /tmp/at60.md   # the 10 s from 60 s after the change
#   SEEDS="1 2" TUNE=family_s=0 launch/adaptation-table.sh /tmp/off.md   # one seed set, the family bank off
#   SWELLCAST_BIN=/path/to/swellcast launch/adaptation-table.sh
#   CARRY=none launch/adaptation-table.sh /tmp/plain.md   # no carried channels
#
# The direct model carries the channels the sea couples (session 24), with the gains a
# ship would fit from a recording of its normal operation: launch/carry-gains.sh on the
# moderate sea (the sea before the change), an hour simulated with seed 1001. Each table
# also counts the direct ratios within 1.2x the rough sea's joint limit (the best
# predictor from every channel's past, `swellcast simulate --joint`), and the pooled
# section gives them against it too.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/adaptation-table.md}
# The scored window: WINDOW seconds from SKIP seconds after the change.
skip=${SKIP:-60}
window=${WINDOW:-60}
bin=${SWELLCAST_BIN:-}
if [[ -z "$bin" ]]; then
  export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
  cargo build --release -q -p swellcast
  bin="$CARGO_TARGET_DIR/release/swellcast"
fi
if [[ "${CARRY:-}" == none ]]; then
  carry=""
elif [[ -z "${CARRY:-}" ]]; then
  carry=$(launch/carry-gains.sh moderate "$bin")
else
  carry=$CARRY
fi
# The rough sea's joint limit over its own, per channel and horizon ("channel:h:factor"):
# a ratio to the own limit divided by it is the ratio to the joint limit.
lim=$(mktemp -d)
"$bin" simulate --sea rough --duration 1 --seed 1 --output "$lim/x.csv" --limits "$lim/l.json" \
  --horizon 0.5,1.0 --joint 2>/dev/null
joint=$(awk '
  /"channel":/ { gsub(/[",]/, "", $2); ch = $2 }
  /"joint": \{/ { blk = "j" } /"own": \{/ { blk = "o" } /"limit": \{/ { blk = "" }
  /"angle_rms":/ { gsub(/,/, "", $2); a = $2 }
  /"horizon_s":/ { gsub(/,/, "", $2); h = $2 + 0; if (blk == "j") j[ch, h] = a; if (blk == "o") o[ch, h] = a; if (!((ch, h) in seen)) { seen[ch, h] = 1; keys[++n] = ch SUBSEP h } }
  END { for (i = 1; i <= n; i++) { split(keys[i], k, SUBSEP); printf "%s:%s:%.6f ", k[1], k[2], j[k[1], k[2]] / o[k[1], k[2]] } }
' "$lim/l.json")
rm -rf "$lim"
# One run: change at $1 s, seed $2.
run() {
  local tune=() carried=()
  if [[ -n "${TUNE:-}" ]]; then tune=(--tune "$TUNE"); fi
  if [[ -n "$carry" ]]; then carried=(--carry "$carry"); fi
  "$bin" skill --sea moderate --change-to rough --change-at "$1" --skip "$skip" --window "$window" \
    --duration $(($1 + skip + window)) --horizon 0.5,1.0 --model direct,oracle --seed "$2" "${tune[@]}" "${carried[@]}" |
    awk -v s="$2" '$1 == "direct" || $1 == "oracle" { print $1, s, $2, $3, $10 }'
}
export -f run
export bin TUNE skip window carry
table() {
  local label=$1 seeds=$2 at s
  for at in 200 250; do
    echo "### $label, change at $at s ($skip-$((skip + window)) s after it; angle/limit at 0.5/1.0 s, direct (oracle))"
    echo
    # JOBS runs at a time (default 2), each printing "model seed channel horizon ratio".
    for s in $seeds; do echo "$at $s"; done | xargs -P "${JOBS:-2}" -L 1 bash -c 'run "$@"' _ | awk -v seeds="$seeds" -v joint="$joint" '
      BEGIN { m = split(joint, jf, " "); for (i = 1; i <= m; i++) { split(jf[i], q, ":"); f[q[1], q[2] + 0] = q[3] } }
      { r[$1, $3, $2, $4] = $5; if (!($3 in seen)) { seen[$3] = 1; order[++n] = $3 } }
      END {
        k = split(seeds, sd, " ")
        printf "| channel |"; for (i = 1; i <= k; i++) printf " seed %s |", sd[i]
        print " direct within 1.2 | oracle within 1.2 | direct within 1.2x oracle | direct within 1.2x the joint limit |"
        printf "|---|"; for (i = 1; i <= k; i++) printf "---|"; print "---|---|---|---|"
        for (c = 1; c <= n; c++) {
          ch = order[c]; ok = 0; oo = 0; rel = 0; oj = 0; printf "| %s |", ch
          for (i = 1; i <= k; i++) {
            a = r["direct", ch, sd[i], "0.5"]; b = r["direct", ch, sd[i], "1"]
            oa = r["oracle", ch, sd[i], "0.5"]; ob = r["oracle", ch, sd[i], "1"]
            ok += (a <= 1.2) + (b <= 1.2); oo += (oa <= 1.2) + (ob <= 1.2)
            rel += (a <= 1.2 * oa) + (b <= 1.2 * ob)
            oj += (a <= 1.2 * f[ch, 0.5]) + (b <= 1.2 * f[ch, 1])
            printf " %.2f/%.2f (%.2f/%.2f) |", a, b, oa, ob
          }
          printf " %d/%d | %d/%d | %d/%d | %d/%d |\n", ok, 2 * k, oo, 2 * k, rel, 2 * k, oj, 2 * k
        }
      }'
    echo
  done
}
tmp=$(mktemp "${out}.XXXX")
trap 'rm -f "$tmp"' EXIT
if [[ -n "${SEEDS:-}" ]]; then
  sets=("seeds $SEEDS|$SEEDS")
else
  sets=("seeds 1-12 (tuned on)|$(seq -s ' ' 1 12)"
    "seeds 13-24 (tuned on since 2026-12-18, session 13)|$(seq -s ' ' 13 24)"
    "seeds 25-36 (tuned on since 2026-12-18, session 13)|$(seq -s ' ' 25 36)"
    "seeds 37-48 (held out until the family detector's arming, session 13)|$(seq -s ' ' 37 48)")
fi
{
  echo "# Adaptation table (generated by launch/adaptation-table.sh; do not edit)"
  echo
  echo "The direct model $skip–$((skip + window)) s after a moderate → rough change of sea state, scored against"
  echo "the rough sea's limit; in brackets the oracle (the rough sea's own Wiener predictor from"
  echo "the $((skip - 5)) s after the change's fade, \`swellcast skill --model oracle\`) on the same samples."
  echo "Every choice of the model's adaptation was measured on seeds 1–6, the later ones (a"
  echo "heading's turn-rate prior, a level channel's shape prior) on seeds 1–12 too, and the"
  echo "centre of the turn-rate prior (session 13) on seeds 1–36; seeds 37–48 were held out"
  echo "until the family bank's detector was made to wait for a full record (seed 44)."
  echo "See docs/skill.md, *Adaptation* and *The oracle*."
  echo
  if [[ -n "$carry" ]]; then
    echo "The direct model carries \`$carry\`"
    echo "(launch/carry-gains.sh on the moderate sea, seed 1001: the gains a ship fits once from a"
    echo "recording). *Within 1.2x the joint limit* divides each ratio by the rough sea's joint"
    echo "over own limit: $joint"
  else
    echo "No carried channels (CARRY=none)."
  fi
  echo
  for set in "${sets[@]}"; do
    table "${set%%|*}" "${set#*|}"
  done | awk -v joint="$joint" '
    BEGIN { mj = split(joint, jf, " "); for (i = 1; i <= mj; i++) { split(jf[i], fq, ":"); f[fq[1], fq[2] + 0] = fq[3] } }
    /^### / { label = $0; sub(/^### /, "", label); sub(/, change at.*/, "", label) }
    /^\| [a-z_]+ \|/ && $2 != "channel" {
      split($(NF - 7), d, "/"); split($(NF - 5), o, "/"); split($(NF - 3), x, "/"); split($(NF - 1), y, "/")
      within[label] += d[1]; of[label] += d[2]; oracle[label] += o[1]; rel[label] += x[1]; wj[label] += y[1]
      if (!(label in seen)) { seen[label] = 1; order[++n] = label }
      ch = $2
      if (!(ch in cseen)) { cseen[ch] = 1; chans[++nc] = ch }
      # The seed cells "a/b (oa/ob)": the direct ratios at 0.5 and 1.0 s, then the oracle.
      k = split($0, cell, "|")
      for (i = 3; i <= k - 5; i++) {
        if (split(cell[i], r, /[\/ ()]+/) >= 5) {
          s5[label, ch] += r[2] * r[2]; s1[label, ch] += r[3] * r[3]; m[label, ch]++
          o5[label, ch] += r[4] * r[4]; o1[label, ch] += r[5] * r[5]
        }
      }
    }
    { print }
    END {
      print "### totals"
      print ""
      print "| seeds | direct within 1.2 | oracle within 1.2 | direct within 1.2x oracle | direct within 1.2x the joint limit |"
      print "|---|---|---|---|---|"
      for (i = 1; i <= n; i++) {
        l = order[i]
        printf "| %s | %d/%d | %d/%d | %d/%d | %d/%d |\n", l, within[l], of[l], oracle[l], of[l], rel[l], of[l], wj[l], of[l]
      }
      print ""
      print "### pooled"
      print ""
      print "Each channel'"'"'s ratios over a seed set'"'"'s runs (both change times) as their RMS, at"
      print "0.5/1.0 s, direct (oracle), from the rounded ratios above."
      print ""
      printf "| seeds |"; for (c = 1; c <= nc; c++) printf " %s |", chans[c]; print ""
      printf "|---|"; for (c = 1; c <= nc; c++) printf "---|"; print ""
      for (i = 1; i <= n; i++) {
        l = order[i]; printf "| %s |", l
        for (c = 1; c <= nc; c++) {
          ch = chans[c]; q = m[l, ch]
          printf " %.3f/%.3f (%.3f/%.3f) |", sqrt(s5[l, ch] / q), sqrt(s1[l, ch] / q),
            sqrt(o5[l, ch] / q), sqrt(o1[l, ch] / q)
        }
        print ""
      }
      print ""
      print "The direct model'"'"'s pooled ratios against the rough sea'"'"'s joint limit (the above over"
      print "the joint/own factor), at 0.5/1.0 s."
      print ""
      printf "| seeds |"; for (c = 1; c <= nc; c++) printf " %s |", chans[c]; print ""
      printf "|---|"; for (c = 1; c <= nc; c++) printf "---|"; print ""
      for (i = 1; i <= n; i++) {
        l = order[i]; printf "| %s |", l
        for (c = 1; c <= nc; c++) {
          ch = chans[c]; q = m[l, ch]
          printf " %.3f/%.3f |", sqrt(s5[l, ch] / q) / f[ch, 0.5], sqrt(s1[l, ch] / q) / f[ch, 1]
        }
        print ""
      }
    }'
} > "$tmp"
mv "$tmp" "$out"
trap - EXIT
echo "wrote $out"

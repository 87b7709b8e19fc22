#!/usr/bin/env bash
# The command line end to end: simulate → calibrate axes → measure → resume after a kill →
# bad input. Every check can fail; the script stops at the first that does.
set -euo pipefail
omni="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# refused WHAT CODE WORD -- COMMAND...: COMMAND fails with exit code CODE ("any": non-zero and not
# a signal) and its output, left in $out, names WORD.
refused() {
  local what=$1 want=$2 word=$3
  shift 4
  set +e
  out=$("$@" 2>&1)
  code=$?
  set -e
  if [ "$want" = any ]; then
    [ $code -ne 0 ] && [ $code -lt 128 ] || fail "$what: exit code $code"
  else
    [ $code -eq "$want" ] || fail "$what: exit code $code"
  fi
  grep -q -- "$word" <<< "$out" || fail "$what: message does not name $word: $out"
}

# 1. Render a coarse outside-in calibration run and the rail test.
"$omni" simulate --experiment calib-outside --step-deg 10 --seed 7 --out "$work/co" >/dev/null
"$omni" simulate --experiment T2 --seed 7 --out "$work/t2" >/dev/null
[ -f "$work/t2/manifest.json" ] || fail "simulate wrote no manifest"

# 2. Calibrate with both methods; each writes a versioned calibration file.
for m in paper bundle; do
  "$omni" calibrate axes --sequence "$work/co" --method $m --out "$work/cal-$m.json" >/dev/null
  grep -q '"omnimeter.calibration"' "$work/cal-$m.json" || fail "calibration file ($m) lacks its format"
done

# 3. Measure the rail: one row per frame, all measured.
"$omni" measure --calibration "$work/cal-bundle.json" --sequence "$work/t2" --out "$work/p.csv" \
  --json "$work/p.json" >/dev/null
rows=$(($(wc -l <"$work/p.csv") - 1))
[ "$rows" -eq 10 ] || fail "expected 10 measured rows, got $rows"
ok=$(tail -n +2 "$work/p.csv" | cut -d, -f5 | grep -c '^ok$' || true)
[ "$ok" -eq 10 ] || fail "expected 10 ok rows, got $ok"
grep -q '"omnimeter.points"' "$work/p.json" || fail "points JSON lacks its format"

# 3b. The paper method's calibration states no uncertainty: measure refuses it (exit 5) naming
#     the file and why, and writes no points.
refused "paper calibration" 5 "cal-paper.json" -- \
  "$omni" measure --calibration "$work/cal-paper.json" --sequence "$work/t2" --out "$work/pp.csv"
grep -q "no calibration uncertainty" <<< "$out" || fail "paper calibration: message: $out"
[ ! -e "$work/pp.csv" ] || fail "paper calibration: points were written"

# 3c. A point sigma limit below every point's sigma: every row refused as uncertain, exit 4.
set +e
"$omni" measure --calibration "$work/cal-bundle.json" --sequence "$work/t2" --out "$work/u.csv" \
  --max-sigma-mm 0.000001 >/dev/null 2>&1
code=$?
set -e
[ $code -eq 4 ] || fail "--max-sigma-mm: exit code $code"
unc=$(tail -n +2 "$work/u.csv" | cut -d, -f5 | grep -c '^uncertain$' || true)
[ "$unc" -eq 10 ] || fail "--max-sigma-mm: expected 10 uncertain rows, got $unc"

# 4. Killed mid-run: the CSV holds the header and 4 rows, the last one torn; --resume finishes it
#    and the result is byte-identical to the uninterrupted run.
head -n 5 "$work/p.csv" >"$work/r.csv"
sed -n 6p "$work/p.csv" | cut -c1-20 | tr -d '\n' >>"$work/r.csv"
"$omni" measure --calibration "$work/cal-bundle.json" --sequence "$work/t2" --out "$work/r.csv" \
  --resume >/dev/null
cmp -s "$work/p.csv" "$work/r.csv" || fail "--resume did not reproduce the uninterrupted run"

# 5. Bad input: a clear one-line error naming what was wrong, a non-zero exit, never a crash.
refused "missing calibration" any "nope.json" -- \
  "$omni" measure --calibration "$work/nope.json" --sequence "$work/t2" --out "$work/x.csv"

sed 's/"pan_deg": *[-0-9.e]*/"pan_deg": "abc"/' "$work/t2/manifest.json" >"$work/m.json"
mv "$work/m.json" "$work/t2/manifest.json"
refused "non-numeric angle" any "pan_deg" -- \
  "$omni" measure --calibration "$work/cal-bundle.json" --sequence "$work/t2" --out "$work/y.csv"

# 6. No hidden defaults: without the sequence's rig copy, calibrate axes names the missing file
#    instead of using the reference rig's board; a random rig is written with its target file.
mv "$work/co/rig.json" "$work/co/rig.json.away"
refused "sequence without its rig copy" 2 "rig.json" -- \
  "$omni" calibrate axes --sequence "$work/co" --method paper --out "$work/z.json"
[ ! -e "$work/z.json" ] || fail "a calibration was written without a board"
"$omni" simulate --random-rig 5 --out "$work/random-5.json" >/dev/null
[ -f "$work/random-5-target.json" ] || fail "simulate --random-rig wrote no target file"
rm "$work/random-5-target.json"
refused "rig without its target file" 2 "random-5-target.json" -- \
  "$omni" simulate --rig "$work/random-5.json" --experiment T2 --out "$work/t2r"

echo "cli end to end: all checks passed"

#!/usr/bin/env bash
# Bad input at the command line (issue 17): every refusal exits 2 with one line naming the file
# and the field, never 1, never a crash, never a silent success. The input files are the issue's
# reproducers (tests/fuzz/regressions, tests/cli/data); each check can fail.
set -euo pipefail
omni="$1"
src="$(cd "$(dirname "$0")/../.." && pwd)"
reg="$src/tests/fuzz/regressions"
data="$src/tests/cli/data"
share="$src/share"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# expect CODE WORDS... -- COMMAND...: runs COMMAND (at most 60 s), checks the exit code and that
# the output holds every word.
expect() {
  local want=$1; shift
  local words=()
  while [ "$1" != "--" ]; do words+=("$1"); shift; done
  shift
  set +e
  out=$(timeout 60 "$@" 2>&1)
  code=$?
  set -e
  [ "$code" -eq "$want" ] || fail "exit $code (want $want): $*: $out"
  for w in "${words[@]}"; do
    grep -qF -- "$w" <<< "$out" || fail "message lacks \"$w\": $*: $out"
  done
}

# A short rail sequence to measure, and a copy of the rig's calibration beside a session.
"$omni" simulate --experiment T2 --seed 3 --max-frames 2 --out "$work/t2" >/dev/null
cal="$share/sessions/paper-2024-calibration.json"

# Item 1: a number no double holds (1e400), in every loader: exit 2, file and field named.
expect 2 "calibration_json/number-overflow.json" "axes.axis1.direction[0]" "out of range" -- \
  "$omni" measure --calibration "$reg/calibration_json/number-overflow.json" --sequence "$work/t2" \
  --out "$work/x.csv"
expect 2 "rig_json/number-overflow.json" "main_camera.fx_px" -- \
  "$omni" simulate --rig "$reg/rig_json/number-overflow.json" --experiment T2 --out "$work/never"
[ ! -e "$work/never" ] || fail "a refused rig left an output folder"
expect 2 "session_json/number-overflow.json" "tracking.frame_rate_hz" -- \
  "$omni" track --session "$reg/session_json/number-overflow.json" --mode point
expect 2 "trajectory_json/number-overflow.json" "duration_s" -- \
  "$omni" track --session "$share/sessions/sim-paper-2024.json" --mode point \
  --trajectory "$reg/trajectory_json/number-overflow.json"
cp -r "$work/t2" "$work/t2-target"
cp "$reg/target_json/number-overflow.json" "$work/t2-target/target.json"
expect 2 "target.json" "pitch_m" -- \
  "$omni" measure --calibration "$cal" --sequence "$work/t2-target" --out "$work/x.csv"
cp -r "$work/t2" "$work/t2-manifest"
python3 - "$work/t2-manifest/manifest.json" <<'PY'
import sys
p = sys.argv[1]
s = open(p).read()
i = s.index('"pan_deg"', s.index('"index": 1'))
j = s.index(',', i)
open(p, 'w').write(s[:i] + '"pan_deg": 1e400' + s[j:])
PY
expect 2 "manifest.json" "frames[1].pan_deg" -- \
  "$omni" measure --calibration "$cal" --sequence "$work/t2-manifest" --out "$work/x.csv"

# Item 2: a camera file with another ViSP model block (Kannala-Brandt), which crashed ViSP's
# reader, is refused before ViSP reads it, naming the file, the element and its line.
cp -r "$work/t2" "$work/t2-camera"
cp "$reg/camera_xml/kannala-brandt-model.xml" "$work/t2-camera/camera_main.xml"
expect 2 "camera_main.xml" "camera[0].model[2].type" "ProjWithKannalaBrandtDistortion" "line 28" -- \
  "$omni" measure --calibration "$cal" --sequence "$work/t2-camera" --out "$work/x.csv"

# Item 3: every field of the points CSV that --resume keeps is checked; a bad row is an error
# naming the line and the column, and the file is left as it was. Each reproducer row of
# tests/cli/data/resume-bad-rows.csv follows a good row (line 2), so the refusal names line 3.
"$omni" measure --calibration "$cal" --sequence "$work/t2" --out "$work/good.csv" >/dev/null
good_row=$(sed -n 2p "$work/good.csv")
columns=("cov_xy_mm2" "frame" "x_mm" "dots" "cov_xx_mm2" "status" "frame" "frame")
words=("expected a number" "expected an integer" "finite" "expected an integer" ">= 0"
       "unknown status" "not one this run measures" "already in the file")
for i in "${!columns[@]}"; do
  { head -1 "$data/resume-bad-rows.csv"; echo "$good_row"; sed -n "$((i + 2))p" "$data/resume-bad-rows.csv"; } \
    >"$work/resume.csv"
  cp "$work/resume.csv" "$work/resume-before.csv"
  expect 2 "resume.csv" "line 3 column" "(${columns[$i]})" "${words[$i]}" -- \
    "$omni" measure --calibration "$cal" --sequence "$work/t2" --out "$work/resume.csv" --resume
  cmp -s "$work/resume.csv" "$work/resume-before.csv" || fail "a refused resume changed the CSV (row $i)"
done

# Item 4: track's --duration and --fps are checked in every mode before anything moves (nan,
# inf and 1e300 were cast to integers and ran 0 frames with exit 0; -5 ran 10 s; fps 0 was taken).
for d in nan inf 1e300 -5; do
  expect 2 "--duration" "got" -- \
    "$omni" track --session "$share/sessions/fake-demo.json" --mode live --duration "$d"
  expect 2 "--duration" -- "$omni" track --session "$share/sessions/sim-paper-2024.json" \
    --mode point --duration "$d"
done
for f in 0 -1 nan inf 1e300; do
  expect 2 "--fps" "got" -- \
    "$omni" track --session "$share/sessions/fake-demo.json" --mode live --duration 1 --fps "$f"
done

# Item 5: the command line's own refusals are exit 2 (CLI11's codes were 105, 106, 114...).
expect 2 "--session" -- "$omni" track --session "$work/no-such-session.json"
expect 2 "--method" -- "$omni" calibrate axes --sequence "$work/t2" --method nope --out "$work/c.json"
expect 2 "--seed" -- "$omni" simulate --experiment T2 --seed 1 --seed 2 --out "$work/twice"
expect 2 "--out" -- "$omni" measure --calibration "$cal" --sequence "$work/t2"
expect 2 "subcommand" -- "$omni" nope
expect 0 "measure" -- "$omni" measure --help

# Item 6: serve with a bad calibration exits 2 like track, for the fake and the rig instrument.
cp "$src/tests/plugin/data/fake-garbage-calibration.json" "$src/tests/plugin/data/garbage-calibration.json" "$work/"
expect 2 "garbage-calibration.json" "not valid JSON" -- "$omni" serve --session "$work/fake-garbage-calibration.json" --listen 127.0.0.1:0
python3 - "$share/sessions/sim-paper-2024.json" "$work/rig-garbage.json" "$work/garbage-calibration.json" "$share" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["calibration"] = sys.argv[3]
j["rig"] = sys.argv[4] + "/rigs/paper-2024.json"
j["target"] = sys.argv[4] + "/targets/paper-7x7.json"
json.dump(j, open(sys.argv[2], "w"))
PY
expect 2 "garbage-calibration.json" -- "$omni" serve --session "$work/rig-garbage.json" --listen 127.0.0.1:0
expect 2 "garbage-calibration.json" -- "$omni" track --session "$work/rig-garbage.json"

# Item 7: a simulated track streams its CSVs (points and frames): killed mid-run (-9) it leaves
# every frame it finished, as whole rows numbered from 1, where it used to write nothing until
# the end. The points CSV is the one `measure` reads back (its own reader checks every field).
"$omni" track --session "$share/sessions/sim-paper-2024.json" --mode point --fps 1000 \
  --duration 100000 --out "$work/points.csv" --frames-out "$work/stream.csv" >/dev/null 2>&1 &
track_pid=$!
for _ in $(seq 1 600); do
  [ -f "$work/stream.csv" ] && [ "$(wc -l < "$work/stream.csv")" -gt 2000 ] && break
  sleep 0.1
done
kill -9 "$track_pid" 2>/dev/null || fail "track ended before it was killed"
wait "$track_pid" 2>/dev/null || true
python3 - "$work/stream.csv" "$work/points.csv" <<'PY' || fail "the streamed CSV of a killed track is not whole rows"
import sys
lines = open(sys.argv[1]).read().split("\n")
assert lines[-1] == "", "the last row is cut"
header, rows = lines[0], lines[1:-1]
assert header.startswith("frame,t_s,state,"), header
assert len(rows) >= 2000, len(rows)  # the wait saw > 2000 lines: header + 2000 rows at least
for k, row in enumerate(rows, start=1):
    assert row.count(",") == header.count(","), row
    assert int(row.split(",")[0]) == k, (k, row)
points = open(sys.argv[2]).read().split("\n")
assert points[-1] == "" and points[0].startswith("frame,step,tag,time_s,status,"), points[0]
assert [int(r.split(",")[0]) for r in points[1:-1]][:2000] == list(range(1, 2001))
assert all(r.split(",")[2] == "\"track\"" for r in points[1:-1])
PY
expect 2 "--frames-out" -- "$omni" track --session "$share/sessions/fake-demo.json" --mode live \
  --duration 1 --frames-out "$work/frames.csv"

# Item 8: an image size the readers refuse is refused when the rig loads, before any output;
# a sequence without frames is an error, not 0 frames measured.
expect 2 "oversized-camera-rig.json" "main_camera.width_px" "200000x1944" -- \
  "$omni" simulate --rig "$data/oversized-camera-rig.json" --experiment T2 --out "$work/big"
[ ! -e "$work/big" ] || fail "a refused rig left an output folder"
mkdir -p "$work/empty"
cp "$data/zero-frames-manifest.json" "$work/empty/manifest.json"
cp "$work/t2/camera_main.xml" "$work/t2/target.json" "$work/empty/"
expect 2 "manifest.json" "frames" "no frames" -- \
  "$omni" measure --calibration "$cal" --sequence "$work/empty" --out "$work/x.csv"

# Item 9: a sim_target the rig does not have names the session file and the field.
python3 - "$share/sessions/sim-paper-2024.json" "$work/bad-target.json" "$share" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["sim_target"] = "no-such-target"
for k in ("rig", "target", "calibration"):
    j[k] = sys.argv[3] + {"rig": "/rigs/paper-2024.json", "target": "/targets/paper-7x7.json",
                          "calibration": "/sessions/paper-2024-calibration.json"}[k]
json.dump(j, open(sys.argv[2], "w"))
PY
expect 2 "bad-target.json" "sim_target" "no-such-target" -- \
  "$omni" track --session "$work/bad-target.json" --mode live --duration 1

# The random study's checkpoint: a rig found there is read, not run (the run ends at once with
# its verdict); one written under other settings, or damaged, is refused naming file and field.
mkdir -p "$work/ck"
settings='"settings":{"calib_step_deg":2,"measure_repeats":1,"points_per_test":0,'
settings+='"calibration_repeats":1,"harmonic_bound_deg":0.03,"max_point_sigma_mm":0.2,'
settings+='"repeatability_override_deg":null}'
echo '{"format":"omnimeter.study-rig","version":1,'"$settings"',"rig":{"rig_seed":12,
 "methods":{"bundle":{"refused":true,"reason":"the normal matrix is near singular"}}},
 "pooled":{}}' > "$work/ck/rig-12.json"
expect 0 "refused: the normal matrix is near singular" -- \
  "$omni" study RANDOM --rigs 1 --first-seed 12 --checkpoint "$work/ck" --json "$work/ck.json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); \
  assert j['rigs_read_from_checkpoint'] == 1 and j['methods']['bundle']['refused'] == 1, j" \
  "$work/ck.json" || fail "the checkpoint's rig was not counted"
expect 2 "rig-12.json" "settings.measure_repeats" "this run has 2" -- \
  "$omni" study RANDOM --rigs 1 --first-seed 12 --repeats 2 --checkpoint "$work/ck"
# A study that adds calibrations up to a target reads a fixed-count study's rig when that count
# already met its target (it would have stopped there), and refuses it, naming the field, when
# not.
joint() {
  echo '{"format":"omnimeter.study-rig","version":1,'"$settings"',"rig":{"rig_seed":12,
   "methods":{"bundle_joint":{"refused":false,"T2":{"nees_sampling_sigma_shared":0.15},
   "R29":{"nees_sampling_sigma_shared":'"$1"'}}}},"pooled":{}}' > "$work/ck/rig-12.json"
}
joint 0.2
expect 0 "from 1 and added until" -- "$omni" study RANDOM --rigs 1 --first-seed 12 \
  --nees-spread-target 0.25 --checkpoint "$work/ck" --json "$work/ck.json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); \
  assert j['rigs_read_from_checkpoint'] == 1 and j['per_rig'][0]['calibration_repeats'] == 1, j; \
  assert j['per_rig'][0]['nees_spread_target_met'] is True, j; \
  assert j['rigs_above_nees_spread_target'] == 0, j" \
  "$work/ck.json" || fail "the fixed-count checkpoint that met the target was not read"
joint 0.3
expect 2 "rig-12.json" "rig.methods.bundle_joint" "R29 0.300" "above this run's target 0.25" -- \
  "$omni" study RANDOM --rigs 1 --first-seed 12 --nees-spread-target 0.25 --checkpoint "$work/ck"
# A rig the adaptive study left above the target at its most calibrations is said to be.
settings="${settings%\}},\"nees_spread_target\":0.25,\"max_calibration_repeats\":1}"
joint 0.3
expect 0 "1 rig(s) left above it at the most" -- "$omni" study RANDOM --rigs 1 --first-seed 12 \
  --nees-spread-target 0.25 --max-calibration-repeats 1 --checkpoint "$work/ck" --json "$work/ck.json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); \
  assert j['per_rig'][0]['nees_spread_target_met'] is False, j; \
  assert j['rigs_above_nees_spread_target'] == 1, j" \
  "$work/ck.json" || fail "a rig left above the target was not counted"
echo '{"format":' > "$work/ck/rig-12.json"
expect 2 "rig-12.json" "not a study checkpoint" -- \
  "$omni" study RANDOM --rigs 1 --first-seed 12 --checkpoint "$work/ck"

echo "bad input: all checks passed"

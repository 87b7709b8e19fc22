#!/usr/bin/env bash
# `omnimeter track --mode live` end to end, in real time: the simulated rig through the session
# (in-process stage, then the PTU emulator as a separate process over TCP), a clean stop on
# SIGINT with every streamed point on disk, and a live camera that is not there.
set -euo pipefail
omni="$1"
share="$OMNI_SHARE_DIR"
work=$(mktemp -d)
emu_pid=""
trap '[ -n "$emu_pid" ] && kill "$emu_pid" 2>/dev/null; rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# json FILE EXPR: evaluates a Python expression over the JSON document `j`.
json() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"; }
# A copy of the reference session with absolute paths and `$2` (a JSON object) merged in.
session() {
  python3 - "$share/sessions/sim-paper-2024.json" "$1" "$2" <<'PY'
import json, os, sys
src, dst, edit = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
j = json.load(open(src))
for k in ("rig", "calibration", "target"):
    j[k] = os.path.normpath(os.path.join(os.path.dirname(src), j[k]))
j.update(edit)
json.dump(j, open(dst, "w"), indent=2)
PY
}

# 1. The rail target followed for 3 s: points stream to the CSV, scored against the truth.
session "$work/sim.json" '{}'
"$omni" track --session "$work/sim.json" --mode live \
  --trajectory "$share/trajectories/t2-rail-100mms.json" --duration 3 \
  --out "$work/rail.csv" --json "$work/rail.json" >/dev/null
for key in frames rate_hz lock_lost_frames reacquisitions mean_abs_err_mm max_abs_err_mm \
  max_pixel_error_px measured_points coverage95 nees_mean; do
  [ "$(json "$work/rail.json" "'$key' in j")" = True ] || fail "summary lacks $key"
done
[ "$(json "$work/rail.json" "j['frames'] >= 15")" = True ] || fail "too few frames: $(cat "$work/rail.json")"
[ "$(json "$work/rail.json" "j['lock_lost_frames']")" = 0 ] || fail "lock lost on the rail"
[ "$(json "$work/rail.json" "j['mean_abs_err_mm'] < 0.3")" = True ] || fail "rail error: $(cat "$work/rail.json")"
rows=$(($(wc -l <"$work/rail.csv") - 1))
[ "$rows" -eq "$(json "$work/rail.json" "j['measured_points']")" ] || fail "CSV rows $rows != points"

# 2. The stage is the PTU emulator, a separate process, over TCP (the driver path of real hardware).
coproc EMU { exec "$omni" emulate ptu --tcp 127.0.0.1:0 --rig "$share/rigs/paper-2024.json"; }
emu_pid=$EMU_PID
read -r -t 10 endpoint <&"${EMU[0]}" || fail "the emulator printed no endpoint"
endpoint=${endpoint##*tcp://}
endpoint=${endpoint##* }
session "$work/ptu.json" "{\"stage\": \"ptu+tcp://$endpoint\"}"
"$omni" track --session "$work/ptu.json" --mode live --duration 3 --json "$work/ptu-run.json" \
  >/dev/null || fail "live tracking over the PTU emulator failed"
[ "$(json "$work/ptu-run.json" "'PTU' in j['instrument']")" = True ] || fail "not the PTU: $(cat "$work/ptu-run.json")"
[ "$(json "$work/ptu-run.json" "j['measured_points'] >= 10 and j['error'] == ''")" = True ] ||
  fail "PTU run: $(cat "$work/ptu-run.json")"
[ "$(json "$work/ptu-run.json" "j['max_abs_err_mm'] < 1.0")" = True ] || fail "PTU run error: $(cat "$work/ptu-run.json")"
kill "$emu_pid"; wait "$emu_pid" 2>/dev/null || true; emu_pid=""

# 3. SIGINT ends a long run cleanly: exit 0, the summary says so, every CSV line is whole.
"$omni" track --session "$work/sim.json" --mode live --duration 60 --out "$work/int.csv" \
  --json "$work/int.json" >/dev/null &
pid=$!
sleep 3
kill -INT $pid
wait $pid || fail "interrupted run exited with $?"
[ "$(json "$work/int.json" "j['interrupted']")" = True ] || fail "summary does not say interrupted"
[ "$(json "$work/int.json" "j['duration_s'] < 30")" = True ] || fail "SIGINT did not stop the run"
fields=$(head -1 "$work/int.csv" | awk -F, '{print NF}')
awk -F, -v n="$fields" 'NF < n { exit 1 }' "$work/int.csv" || fail "a torn CSV line"

# 4. A live camera that is not there: a clear error naming the device, a non-zero exit.
session "$work/v4l2.json" "{\"camera\": \"v4l2:/dev/omnimeter-no-camera\", \"stage\": \"ptu+tcp://127.0.0.1:1\", \"camera_model\": \"$share/cameras/paper-2024-main.xml\", \"sim_target\": \"\"}"
set +e
python3 - "$work/v4l2.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); del j["sim_target"]; json.dump(j, open(sys.argv[1], "w"))
PY
out=$("$omni" track --session "$work/v4l2.json" --duration 1 2>&1)
rc=$?
set -e
[ $rc -ne 0 ] || fail "a missing camera exited 0"
[ $rc -lt 128 ] || fail "a missing camera crashed ($rc)"
grep -q "omnimeter-no-camera" <<< "$out" || fail "error does not name the camera: $out"
echo "track_live: all checks passed"

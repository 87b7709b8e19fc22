#!/usr/bin/env bash
# Board files on the command line (issue 13, docs/calibration.md "Boards"):
# 1. `calibrate intrinsics --board` with the dot target ("type": "dot_target"), on the main
#    camera's images of a rendered inside-out run (--sequence, and the same images as a plain
#    folder with --images): px, py, u0, v0 within 3 sigma of the sequence's true camera, by the
#    covariance the report states.
# 2. `calibrate axes --board FILE`: a board file holding the rig's checkerboard gives the same
#    calibration as the sequence's own board, and says so; a circle-grid board is refused with
#    exit 2, naming the file and its type, and nothing is written.
set -euo pipefail
omni="$1"
src="$(cd "$(dirname "$0")/../.." && pwd)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# 1. The dot target as a board.
"$omni" simulate --experiment calib-inside --seed 3 --max-frames 24 --out "$work/ci" >/dev/null 2>&1
dots="$src/share/boards/paper-7x7-target.json"
out=$("$omni" calibrate intrinsics --sequence "$work/ci" --camera main --board "$dots" \
  --out "$work/cam.xml" 2>/dev/null) || fail "dot target calibration failed: $out"
echo "$out"
grep -qF "board paper-7x7-target (dot target paper-7x7" <<< "$out" || fail "board not named: $out"
grep -qF "24 of 24 images used" <<< "$out" || fail "frames not all used: $out"
grep -qF "perspective bias corrected" <<< "$out" || fail "no bias correction: $out"
mkdir "$work/img"
cp "$work/ci"/*_main.pgm "$work/img/"
"$omni" calibrate intrinsics --images "$work/img" --board "$dots" --out "$work/cam-i.xml" \
  >/dev/null 2>&1 || fail "--images with the dot target failed"
python3 - "$work/cam.json" "$work/cam-i.json" "$work/ci/rig.json" <<'PY' || fail "dot target: not the true camera"
import json, sys
rig = json.load(open(sys.argv[3]))["main_camera"]
truth = {"px": rig["fx_px"], "py": rig["fy_px"], "u0": rig["u0_px"], "v0": rig["v0_px"]}
for path in sys.argv[1:3]:
    r = json.load(open(path))
    assert r["board"]["type"] == "dot_target", r["board"]
    assert r["board"]["target_path"].endswith("paper-7x7.json"), r["board"]
    assert len(r["centre_bias_round_change_px"]) >= 1
    for k, t in truth.items():
        e, s = r["parameters"][k], r["sigma"][k]
        print("%s %s: truth %.3f, estimated %.3f, sigma %.3f (%.2f sigma)" % (path, k, t, e, s, (e - t) / s))
        assert s > 0 and abs(e - t) < 3 * s, (k, t, e, s)
PY

# 2. calibrate axes --board.
"$omni" simulate --experiment calib-outside --step-deg 10 --seed 7 --out "$work/co" >/dev/null 2>&1
python3 - "$work/co/rig.json" "$work/checker.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["board"]
doc = {"format": "omnimeter.board", "version": 1, "name": "rig-checker", "type": "checkerboard"}
doc.update({k: b[k] for k in ("inner_cols", "inner_rows", "square_m", "margin_m")})
json.dump(doc, open(sys.argv[2], "w"))
PY
"$omni" calibrate axes --sequence "$work/co" --method bundle --out "$work/cal-seq.json" >/dev/null 2>&1 \
  || fail "calibration with the sequence's board failed"
out=$("$omni" calibrate axes --sequence "$work/co" --method bundle --board "$work/checker.json" \
  --out "$work/cal-board.json" 2>/dev/null) || fail "calibration with --board failed: $out"
grep -qF "calibrate: board from --board $work/checker.json (checkerboard 9x6 inner corners" <<< "$out" \
  || fail "--board not printed: $out"
python3 - "$work/cal-seq.json" "$work/cal-board.json" <<'PY' || fail "--board gave another calibration"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for d in (a, b):
    d["provenance"].pop("date_utc", None)
assert a == b, "the calibrations differ"
PY

set +e
err=$("$omni" calibrate axes --sequence "$work/co" --method bundle \
  --board "$src/share/boards/visp-grid36.json" --out "$work/cal-grid.json" 2>&1 >/dev/null)
code=$?
set -e
[ "$code" -eq 2 ] || fail "circle-grid board: exit $code (want 2): $err"
grep -qF "$src/share/boards/visp-grid36.json" <<< "$err" || fail "the file is not named: $err"
grep -qF '"circles_symmetric"' <<< "$err" || fail "the type is not named: $err"
[ ! -e "$work/cal-grid.json" ] || fail "a calibration was written with a circle-grid board"
echo "board_cli: ok"

#!/usr/bin/env bash
# `calibrate intrinsics --images DIR --board FILE` on ViSP's grid36 photographs (issue 13): the
# XML and its report are written, a non-image in the folder is skipped with its reason (printed
# and in the report), --plot writes the residual plot and a log gets progress lines, too few
# usable frames exit 5 listing the skipped ones, bad input exits 2.
set -euo pipefail
omni="$1"
src="$(cd "$(dirname "$0")/../.." && pwd)"
board="$src/share/boards/visp-grid36.json"
photos=/usr/share/visp-images-data/ViSP-images/calibration
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir "$work/img"
cp "$photos"/grid36-0[1-4].pgm "$work/img/"
echo "notes of the session" > "$work/img/notes.txt"
out=$("$omni" calibrate intrinsics --images "$work/img" --board "$board" --out "$work/cam.xml" 2>&1) \
  || fail "calibration failed: $out"
echo "$out"
grep -qF "4 of 5 images used" <<< "$out" || fail "no frame count: $out"
grep -qF "per point" <<< "$out" || fail "RMS convention not said: $out"
grep -qF "grid36-01.pgm: used, rms" <<< "$out" || fail "no frame line: $out"
line=$(grep -F "grid36-01.pgm: used" <<< "$out") || fail "no frame line: $out"
grep -qF "edge sigma" <<< "$line" || fail "blur not said: $out"
grep -qF "notes.txt: skipped: not an image" <<< "$out" || fail "non-image not reported: $out"
grep -qF "perspectiveProjWithDistortion" "$work/cam.xml" || fail "no camera XML"
python3 - "$work/cam.json" <<'PY' || fail "report"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["format"] == "omnimeter.intrinsics_report", r["format"]
f = {x["file"].rsplit("/", 1)[1]: x for x in r["frames"]}
assert len(f) == 5, f
assert not f["notes.txt"]["used"] and f["notes.txt"]["reason"].startswith("not an image"), f
assert all(f["grid36-0%d.pgm" % i]["used"] and f["grid36-0%d.pgm" % i]["rms_px"] > 0 for i in range(1, 5))
assert all(0 < f["grid36-0%d.pgm" % i]["edge_sigma_px"] < 3 and f["grid36-0%d.pgm" % i]["edge_blur_px"] >= 0 and "edge sigma" in f["grid36-0%d.pgm" % i]["centres"] for i in range(1, 5)), f
assert all(r["sigma"][k] > 0 for k in ("px", "py", "u0", "v0", "kud")), r["sigma"]
assert len(r["covariance"]) == 5 and r["image_width_px"] == 640
PY

# --plot FILE.svg with stderr to a log (not a terminal), on 20 files (each photograph 5 times): a
# progress line per tenth of the files, the SVG written (well-formed, an arrow per point, a label
# per image) and named in the output; a --plot path in a missing folder is refused before the
# run, naming it, with nothing written.
mkdir "$work/img20"
for i in 1 2 3 4; do
  for c in a b c d e; do cp "$photos/grid36-0$i.pgm" "$work/img20/grid36-0$i$c.pgm"; done
done
"$omni" calibrate intrinsics --images "$work/img20" --board "$board" --out "$work/cam-p.xml" \
  --plot "$work/residuals.svg" > "$work/out" 2> "$work/log" \
  || fail "calibration failed: $(cat "$work/out" "$work/log")"
cat "$work/out" "$work/log"
for n in 2 4 6 8 10 12 14 16 18 20; do
  grep -qxF "detecting: $n/20 frames ($((n * 5)) %)" "$work/log" || fail "no progress line $n/20"
done
[ "$(grep -c '^detecting: ' "$work/log")" -eq 10 ] || fail "not one line per tenth of the files"
grep -qF -- "-> $work/residuals.svg" "$work/out" || fail "the plot is not named in the output"
[ -s "$work/residuals.svg" ] || fail "no SVG"
python3 - "$work/residuals.svg" <<'PY' || fail "SVG"
import sys, xml.etree.ElementTree as ET
root = ET.parse(sys.argv[1]).getroot()
ns = "{http://www.w3.org/2000/svg}"
assert root.tag == ns + "svg", root.tag
lines = [e for e in root.iter(ns + "line") if e.get("class") == "residual"]
assert len(lines) == 20 * 36, len(lines)
labels = ["".join(e.itertext()) for e in root.iter(ns + "text") if e.get("class") == "image-label"]
assert len(labels) == 20, labels
for i in range(1, 5):
    assert any("grid36-0%de.pgm: rms " % i in l for l in labels), labels
PY

# A --plot path in a missing folder: exit 2 before the run, the path named, nothing written.
set +e
err=$("$omni" calibrate intrinsics --images "$work/img" --board "$board" --out "$work/c4.xml" \
  --plot "$work/nope/r.svg" 2>&1 >/dev/null)
code=$?
set -e
[ "$code" -eq 2 ] || fail "bad --plot path: exit $code (want 2): $err"
grep -qF "$work/nope/r.svg" <<< "$err" || fail "the bad path is not named: $err"
[ ! -e "$work/nope" ] && [ ! -e "$work/c4.xml" ] || fail "something was written for a bad --plot"

# Too few usable frames: exit 5, every skipped frame named with its reason.
rm "$work/img/grid36-03.pgm" "$work/img/grid36-04.pgm"
head -c 1000 "$photos/grid36-03.pgm" > "$work/img/grid36-03.pgm"
set +e
out=$("$omni" calibrate intrinsics --images "$work/img" --board "$board" --out "$work/c2.xml" 2>&1)
code=$?
set -e
[ "$code" -eq 5 ] || fail "exit $code (want 5): $out"
grep -qF "2 of 4 images usable, at least 3" <<< "$out" || fail "no count: $out"
grep -qF "grid36-03.pgm: corrupt:" <<< "$out" || fail "corrupt frame not listed: $out"
grep -qF "notes.txt: not an image" <<< "$out" || fail "non-image not listed: $out"
[ ! -e "$work/c2.xml" ] || fail "an XML was written for a refused calibration"

# Bad input: exit 2.
set +e
"$omni" calibrate intrinsics --images "$work/img" --out "$work/c3.xml" >/dev/null 2>&1; c1=$?
"$omni" calibrate intrinsics --images "$work/nope" --board "$board" --out "$work/c3.xml" >/dev/null 2>&1; c2=$?
set -e
[ "$c1" -eq 2 ] || fail "--images without --board: exit $c1"
[ "$c2" -eq 2 ] || fail "--images of a missing folder: exit $c2"
echo "intrinsics_cli: ok"

#!/usr/bin/env bash
# Regenerates the recording seeds of fuzz/corpus/ from `probeless synth`
# output: recording.json, frames.jsonl lines and 32x24 images (the size
# fuzz_frame_image's camera has), plus the image variants recording-v1 allows
# (16-bit, grey, with alpha), converted from the synthetic frame.
# The request and config seeds are written by hand; regress-* files are inputs
# that once failed and stay as they are.
# Usage: fuzz/make_corpus.sh [path/to/probeless]   (default build/src/cli/probeless)
set -euo pipefail
cd "$(dirname "$0")/.."
probeless=${1:-build/src/cli/probeless}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$probeless" synth "$tmp/disp" --width 32 --height 24 --frames 3 --with-disparity --pan-tilt --sky-samples 4 >/dev/null
"$probeless" synth "$tmp/plain" --width 32 --height 24 --frames 2 --no-sun --sky-samples 4 >/dev/null

c=fuzz/corpus
cp "$tmp/disp/recording.json" $c/recording_json/synth-disparity.json
cp "$tmp/plain/recording.json" $c/recording_json/synth-plain.json
sed -n 1p "$tmp/disp/frames.jsonl" >$c/frames_line/synth-disparity.jsonl
sed -n 3p "$tmp/disp/frames.jsonl" >$c/frames_line/synth-pan-tilt.jsonl
sed -n 2p "$tmp/plain/frames.jsonl" >$c/frames_line/synth-plain.jsonl
# The reader hands the parser lines without their newline.
for f in $c/frames_line/synth-*.jsonl; do printf '%s' "$(cat "$f")" >"$f"; done

cp "$tmp/disp/left/000000.png" $c/frame_image/synth-rgb8.png
cp "$tmp/disp/disparity/000000.png" $c/frame_image/synth-disparity16.png
/usr/bin/python3 - "$tmp/disp/left/000000.png" $c/frame_image <<'PY'
import sys, cv2, numpy as np
src, out = sys.argv[1], sys.argv[2]
bgr = cv2.imread(src, cv2.IMREAD_UNCHANGED)
cv2.imwrite(out + "/synth-rgb16.png", bgr.astype(np.uint16) * 257)
cv2.imwrite(out + "/synth-grey8.png", cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
cv2.imwrite(out + "/synth-rgba8.png", cv2.cvtColor(bgr, cv2.COLOR_BGR2BGRA))
cv2.imwrite(out + "/synth-rgb8-wrong-size.png", bgr[:, :31])
PY
echo "seeds written to $c"

#!/usr/bin/env bash
# speculum and the llvmpipe reference on the benchmark scenes, side by side: ROUNDS rounds,
# each timing every scene with both renderers one after the other (the machine is noisy, so
# only what ran in the same minutes is compared), then the median over rounds of each median.
# Usage: [MSAA=N] bench/side_by_side.sh [ROUNDS] [FRAMES] [SCENE...]   (after
#        ../shared/bench/setup.sh and cargo build --release; the scenes default to all of them)
# MSAA=N (default 1) multisamples both sides: `--msaa N` to every reference (each draws into an
# N-times multisampled framebuffer and resolves it inside the timed frame; the shared
# reference's scenes through bench/msaa_reference.py) and to `speculum bench`.
# A scene speculum cannot render yet (an error from `speculum bench`) gets "n/a" in its column.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-3}
FRAMES=${2:-20}
shift $(( $# < 2 ? $# : 2 ))
SCENES=("$@")
if [ ${#SCENES[@]} -eq 0 ]; then
  SCENES=(boxes envsphere spheremap refract mirror mirrors2 studio-chrome studio-chrome-trilinear pbr dense mirror-shadows)
fi
PY=${BENCH_VENV:-$HOME/.cache/speculum-bench/venv}/bin/python
REF=${BENCH_DIR:-../shared/bench}
BIN=${SPECULUM:-target/release/speculum}
MSAA=${MSAA:-1}
case "$MSAA" in
  ''|*[!0-9]*|0) echo "MSAA must be a sample count (1, 2, 4 or 8), got '$MSAA'" >&2; exit 2 ;;
esac
msaa=(--msaa "$MSAA")
# At 1 sample speculum is asked nothing new, so the script runs on a speculum without --msaa.
ours_msaa=()
if [ "$MSAA" != 1 ]; then ours_msaa=(--msaa "$MSAA"); fi
out=$(mktemp)
for round in $(seq "$ROUNDS"); do
  for s in "${SCENES[@]}"; do
    scene=$s
    flags=()
    size=1920x1080
    if [ "$s" = boxes ]; then
      ref=$(LP_NUM_THREADS=2 "$PY" bench/lit_boxes_reference.py --bench-dir "$REF" --frames "$FRAMES" "${msaa[@]}" | tail -1)
    elif [ "$s" = studio-chrome ] || [ "$s" = studio-chrome-trilinear ]; then
      # The default lookup path filters anisotropically (up to 16 lookups), so llvmpipe is
      # asked for the same; the trilinear row turns it off on both sides.
      aniso=16
      if [ "$s" = studio-chrome-trilinear ]; then
        aniso=1
        scene=studio-chrome
        flags=(--anisotropy 1)
      fi
      ref=$(LP_NUM_THREADS=2 "$PY" bench/studio_chrome_reference.py --bench-dir "$REF" --speculum "$BIN" \
        --frames "$FRAMES" --anisotropy "$aniso" "${msaa[@]}" | tail -1)
    elif [ "$s" = mirror-shadows ]; then
      ref=$(LP_NUM_THREADS=2 "$PY" bench/mirror_shadows_reference.py --bench-dir "$REF" --frames "$FRAMES" "${msaa[@]}" | tail -1)
    elif [ "$s" = dense ]; then
      ref=$(LP_NUM_THREADS=2 "$PY" bench/dense_reference.py --bench-dir "$REF" --frames "$FRAMES" "${msaa[@]}" | tail -1)
    elif [ "$s" = pbr ]; then
      # The physically based sphere grid at its own size; the reference filters the same IBL
      # with speculum (outside the timed frames).
      size=1280x720
      ref=$(LP_NUM_THREADS=2 "$PY" bench/pbr_reference.py --bench-dir "$REF" --speculum "$BIN" \
        --frames "$FRAMES" "${msaa[@]}" | tail -1)
    else
      # The shared reference's renderer, as it is at 1 sample, multisampled above.
      ref=$(LP_NUM_THREADS=2 "$PY" bench/msaa_reference.py --bench-dir "$REF" --scene "$s" --frames "$FRAMES" \
        --warmup 3 "${msaa[@]}" | tail -1)
    fi
    ours=$("$BIN" bench "scenes/bench/$scene.toml" --size "$size" --threads 2 --frame-count "$FRAMES" \
      "${flags[@]}" "${ours_msaa[@]}" | tail -1) || ours=median_ms=nan
    echo "$s ${ref#median_ms=} ${ours#median_ms=}" >> "$out"
  done
done
python3 - "$out" "$MSAA" <<'PY'
import sys, statistics
rows = {}
for line in open(sys.argv[1]):
    s, ref, ours = line.split()
    rows.setdefault(s, []).append((float(ref), float(ours)))
msaa = "" if sys.argv[2] == "1" else f", {sys.argv[2]}x MSAA"
print(f"| scene{msaa} | llvmpipe (ms) | speculum (ms) | speed vs llvmpipe |")
print("|---|---:|---:|---:|")
for s, v in rows.items():
    ref = statistics.median(r for r, _ in v)
    ours = statistics.median(o for _, o in v)
    if ours != ours:  # nan: speculum could not render it
        print(f"| {s} | {ref:.1f} | n/a | n/a |")
    else:
        print(f"| {s} | {ref:.1f} | {ours:.1f} | {ref / ours:.2f}x |")
PY
rm -f "$out"

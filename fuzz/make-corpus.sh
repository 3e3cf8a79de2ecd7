#!/usr/bin/env bash
# Rebuilds the seed corpus under fuzz/corpus/ from the repository's own files: tiny maps
# made from data/ with `speculum convert`, the scenes under scenes/ and the broken-file
# corpus of crates/scene/tests/broken, and broken variants of each (cut short, wrong magic,
# bytes flipped). Run from anywhere after `cargo build --release`: `fuzz/make-corpus.sh`.
# Every file stays well under 100 KB; the whole corpus is a few hundred KB.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/speculum
[ -x "$bin" ] || { echo "build the binary first: cargo build --release" >&2; exit 1; }
c=fuzz/corpus
rm -rf "$c"
mkdir -p "$c"/{scene,obj,gltf,image,layout,convert,ktx2}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Broken variants of a seed file $1 written as $2.*: the first half, the first 64 bytes,
# the magic of another format in front of its body, and every 97th byte flipped.
broken() {
  local f=$1 out=$2 n
  n=$(stat -c %s "$f")
  head -c $((n / 2)) "$f" >"$out.half"
  head -c 64 "$f" >"$out.head"
  { printf '\x89PNG\r\n\x1a\n'; tail -c +9 "$f"; } >"$out.magic"
  python3 -c 'import sys; b = bytearray(open(sys.argv[1], "rb").read())
for i in range(13, len(b), 97): b[i] ^= 0x5a
open(sys.argv[2], "wb").write(b)' "$f" "$out.flip"
}

# --- images: every layout and format at a few texels, from the real data ---
conv() { "$bin" convert --quiet "$@"; }
conv data/hdri/studio.hdr "$c/image/studio-16.hdr" --size 16
conv data/hdri/studio.hdr "$c/image/studio-16.png" --size 16
conv data/hdri/sunset.hdr "$c/image/sunset-16.jpg" --size 16
conv data/hdri/sunset.hdr "$c/image/sunset-16-openexr.exr" --size 16
conv data/hdri/studio_512x256_dwab.exr "$c/image/studio-8-sphere.exr" --to sphere --size 8
conv data/openexr_envmaps/OrientationCube.exr "$c/image/orientation-4-vstrip-openexr.exr" --size 4
conv data/openexr_envmaps/OrientationCube.exr "$c/image/orientation-4-hcross.png" --to hcross --size 4
conv data/openexr_envmaps/WavyLinesLatLong.exr "$c/image/wavy-4-vcross.hdr" --to vcross --size 4
conv data/openexr_envmaps/WavyLinesLatLong.exr "$c/image/wavy-4-hstrip.jpg" --to hstrip --size 4
conv data/openexr_envmaps/WavyLinesSphere.exr "$c/image/wavy-8-octahedral.exr" --to octahedral --size 8
conv data/openexr_envmaps/StageEnvLatLong.exr "$c/image/stage-8-paraboloid.exr" --to paraboloid --size 8
conv data/openexr_envmaps/StageEnvCube.exr "$c/image/stage-4-vstrip.png" --to vstrip --size 4
# OpenEXR compressions, tiles and levels the converter does not write (see the example).
cargo run --quiet -p fuzzing --example exr_seeds -- "$c/image"
# A header claiming 100000x100000 pixels (the envmap tests' file).
cp crates/envmap/tests/data/claims_100000x100000.exr "$c/image/"
# Refused formats: a GIF and a text file.
printf 'GIF89a\x01\x00\x01\x00\x00\x00\x00;' >"$c/image/tiny.gif"
printf 'hello, not an image\n' >"$c/image/text.txt"
for f in "$c"/image/studio-16.hdr "$c"/image/studio-16.png "$c"/image/sunset-16.jpg \
  "$c"/image/sunset-16-openexr.exr "$c"/image/stage-4-vstrip.png; do
  broken "$f" "$c/image/broken-$(basename "$f")"
done
# The converter starts from the same small images (its targets skip large ones).
cp "$c"/image/* "$c/convert/"

# --- scenes: every scene file, its paths pointed at the target's fixtures ---
# (fuzzing::fixtures: m.obj, m.gltf, e.png, s.png, faces/); a `/` would make it skipped.
scene_seed() {
  sed -e 's#"[^"]*\.obj"#"m.obj"#g' -e 's#"[^"]*\.gltf"#"m.gltf"#g' \
    -e 's#"[^"]*\.\(exr\|hdr\|png\|jpg\)"#"e.png"#g' -e 's#"[^"]*humus_bridge2"#"faces"#g' \
    -e 's#/# #g' -e 's#\.\.\+#.#g' "$1" >"$2"
}
for f in scenes/*.toml scenes/bench/*.toml; do
  scene_seed "$f" "$c/scene/$(echo "${f#scenes/}" | tr / -)"
done
for f in crates/scene/tests/broken/*.toml; do
  scene_seed "$f" "$c/scene/broken-$(basename "$f")"
done
scene_seed crates/scene/src/default.toml "$c/scene/default.toml"

# --- OBJ: the teapot, the start of the bunny, the broken one, and a few small forms ---
cp data/meshes/teapot.obj "$c/obj/"
head -n 300 data/meshes/bunny.obj >"$c/obj/bunny-start.obj"
cp crates/scene/tests/broken/meshes/broken.obj "$c/obj/"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n' >"$c/obj/quad-uv-normal.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\no second\nv 0 0 1\nf -1 -2 -3\n' >"$c/obj/negative-indices.obj"
printf 'v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n' >"$c/obj/degenerate.obj"
broken data/meshes/teapot.obj "$tmp/teapot"
cp "$tmp/teapot.half" "$c/obj/broken-teapot-half.obj"
cp "$tmp/teapot.flip" "$c/obj/broken-teapot-flip.obj"

# --- glTF: the scene mesh as JSON and as binary GLB, the broken ones ---
cp scenes/meshes/cubes.gltf "$c/gltf/"
cp crates/scene/tests/broken/meshes/*.gltf "$c/gltf/"
python3 - "$c/gltf/cubes.gltf" "$c/gltf/cubes.glb" <<'EOF'
import base64, json, struct, sys
doc = json.load(open(sys.argv[1]))
uri = doc["buffers"][0].pop("uri")
blob = base64.b64decode(uri.split(",", 1)[1])
blob += b"\0" * (-len(blob) % 4)
doc["buffers"][0]["byteLength"] = len(blob)
js = json.dumps(doc, separators=(",", ":")).encode()
js += b" " * (-len(js) % 4)
body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(blob), 0x004E4942) + blob
open(sys.argv[2], "wb").write(struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body)
EOF
for f in cubes.gltf cubes.glb; do
  broken "$c/gltf/$f" "$c/gltf/broken-$f"
done

# --- layout: image sizes (width, height as little-endian u32) ---
size() { python3 -c 'import struct, sys; sys.stdout.buffer.write(struct.pack("<II", int(sys.argv[1]), int(sys.argv[2])))' "$1" "$2" >"$c/layout/$1x$2"; }
for wh in "4096 3072" "768 1024" "6144 1024" "256 1536" "1000 500" "1001 500" "480 480" \
  "0 0" "1 6" "4294967295 4294967295" "715827883 4294967295" "4294967292 3221225469"; do
  size $wh
done

find "$c" -type f -size +100k -printf 'too large: %p\n' | grep . && exit 1
du -sh "$c"

# --- KTX2: tiny IBL chains in both texel formats, and their broken variants ---
"$bin" ibl --quiet data/hdri/studio_512x256_zip.exr -o "$tmp/k16" --face-size 4 --samples 16 \
  --irradiance-size 2 --dfg-size 2
"$bin" ibl --quiet data/hdri/sunset_512x256_zip.exr -o "$tmp/k32" --face-size 2 --samples 16 \
  --irradiance-size 1 --dfg-size 2 --ktx2-format rgba32f
for k in k16 k32; do
  for f in specular irradiance; do
    cp "$tmp/$k/$f.ktx2" "$c/ktx2/$k-$f.ktx2"
    broken "$c/ktx2/$k-$f.ktx2" "$c/ktx2/$k-$f"
  done
done

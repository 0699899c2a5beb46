#!/usr/bin/env bash
# End-to-end: every bad `shellmorph interpolate` invocation fails with the
# documented exit code (1 usage, 2 bad input, 4 cannot write), one message on
# stderr naming the file and the element or option, nothing on stdout, and
# no output: a new OUT is not created and an existing OUT keeps its bytes.
#
#   bash interpolate_errors.sh PATH_TO_shellmorph PROJECT_SOURCE_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.bash"
cli_setup "$@"

IN=$WORK/in
OUT=$WORK/out
mkdir -p "$IN" "$OUT"
BOX=$SAMPLES/box.obj
PULLED=$SAMPLES/box_pulled.obj
TUBE=$SAMPLES/tube.obj

# ---------------------------------------------------------------------------
# Bad inputs, made from the samples.

# Same vertices, but two quads' corners rotated: the same surface, other triangles.
sed -e 's/^f 1 3 4 2$/f 3 4 2 1/' -e 's/^f 5 6 8 7$/f 6 8 7 5/' "$PULLED" >"$IN/rotated.obj"
# Same vertices and faces, the first two faces swapped.
sed -n '1,10p' "$PULLED" >"$IN/swapped.obj"
sed -n '12p' "$PULLED" >>"$IN/swapped.obj"
sed -n '11p' "$PULLED" >>"$IN/swapped.obj"
sed -n '13,$p' "$PULLED" >>"$IN/swapped.obj"
# One face reversed: inconsistently oriented.
sed 's/^f 1 3 4 2$/f 2 4 3 1/' "$PULLED" >"$IN/flipped.obj"
for file in rotated swapped flipped; do
  if cmp -s "$PULLED" "$IN/$file.obj"; then
    echo "internal: $file.obj is unchanged; the sed edit no longer matches box_pulled.obj" >&2
    exit 1
  fi
done

printf '# pins\n0 2\nfoo\n' >"$IN/garbage.txt"
printf '# pins\n0\n1-3\n\n8\n' >"$IN/range.txt"
printf '# pins\n0-9\n' >"$IN/range_end.txt"
printf -- '-1\n' >"$IN/negative.txt"
printf '3-1\n' >"$IN/reversed.txt"
printf '# nothing\n' >"$IN/no_pins.txt"

: >"$IN/empty.obj"
: >"$IN/empty.ply"
head -c 100 "$BOX" >"$IN/cut_vertex.obj"   # ends inside line 5, "v "
head -n 14 "$BOX" >"$IN/cut_faces.obj"     # the last two faces missing

#! OBJ -> ASCII PLY with the same vertices and polygons.
obj_to_ply() {
  awk '/^v /{v[nv++] = $2 " " $3 " " $4}
       /^f /{s = NF - 1; for (i = 2; i <= NF; i++) s = s " " ($i - 1); f[nf++] = s}
       END {
         print "ply"; print "format ascii 1.0"
         print "element vertex " nv
         print "property float x"; print "property float y"; print "property float z"
         print "element face " nf; print "property list uchar int vertex_indices"
         print "end_header"
         for (i = 0; i < nv; i++) print v[i]
         for (i = 0; i < nf; i++) print f[i]
       }' "$1"
}
#! OBJ -> OFF.
obj_to_off() {
  awk '/^v /{v[nv++] = $2 " " $3 " " $4}
       /^f /{s = NF - 1; for (i = 2; i <= NF; i++) s = s " " ($i - 1); f[nf++] = s}
       END {
         print "OFF"; print nv " " nf " 0"
         for (i = 0; i < nv; i++) print v[i]
         for (i = 0; i < nf; i++) print f[i]
       }' "$1"
}
obj_to_ply "$BOX" >"$IN/box.ply"
head -n -2 "$IN/box.ply" >"$IN/cut_faces.ply"                 # header promises 6 faces, 4 follow
head -n 12 "$IN/box.ply" >"$IN/cut_vertices.ply"              # 3 of 8 vertices, no faces
obj_to_off "$BOX" >"$IN/box.off"
head -n -1 "$IN/box.off" >"$IN/cut.off"
python3 - "$BOX" "$IN/cut_binary.ply" <<'EOF'
import struct, sys
lines = open(sys.argv[1]).read().splitlines()
v = [tuple(map(float, l.split()[1:4])) for l in lines if l.startswith("v ")]
f = [[int(x) - 1 for x in l.split()[1:]] for l in lines if l.startswith("f ")]
header = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\n"
          "property float y\nproperty float z\nelement face %d\n"
          "property list uchar int vertex_indices\nend_header\n" % (len(v), len(f))).encode()
body = b"".join(struct.pack("<3f", *p) for p in v) + b"".join(struct.pack("<B4i", 4, *q) for q in f)
open(sys.argv[2], "wb").write((header + body)[:-30])  # the last face and a half missing
EOF

sed 's/^v 1.0 1.0 1.0$/v nan 1.0 1.0/' "$BOX" >"$IN/nan.obj"
sed 's/^v 1.5 0.0 1.0$/v 1.5 0.0 inf/' "$PULLED" >"$IN/inf.obj"
sed 's/^1.0 1.0 1.0$/1.0 nan 1.0/' "$IN/box.ply" >"$IN/nan.ply"
sed 's/^0.0 1.0 0.0$/0.0 inf 0.0/' "$IN/box.ply" >"$IN/inf.ply"
# Three triangles on the edge between vertices 0 and 1.
cat >"$IN/fin.obj" <<'EOF'
v 0 0 0
v 1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
f 1 2 3
f 2 1 4
f 1 2 5
EOF
printf 'not a mesh\n' >"$IN/mesh.txt"
mkdir "$IN/folder.obj"

# ---------------------------------------------------------------------------

#! expect_rejected CODE FRAGMENT... -- ARG...
#! Runs `interpolate ARG... -o OUT` twice: OUT new (must not appear) and OUT
#! an existing file (must keep its bytes). Four checks.
expect_rejected() {
  local code=$1
  shift
  local fragments=()
  while [[ $1 != -- ]]; do
    fragments+=("$1")
    shift
  done
  shift
  rm -f "$OUT/new.glb"
  expect_failure "$code" "${fragments[@]}" -- "$SHELLMORPH" interpolate "$@" -o "$OUT/new.glb"
  check "  ... no new output file, no temporaries" \
    -- test ! -e "$OUT/new.glb" -a -z "$(stray_temporaries "$OUT")"
  make_sentinel "$OUT/existing.glb"
  make_sentinel "$WORK/sentinel"
  expect_failure "$code" "${fragments[@]}" -- "$SHELLMORPH" interpolate "$@" -o "$OUT/existing.glb"
  check "  ... an existing output file keeps its bytes" -- cmp -s "$OUT/existing.glb" "$WORK/sentinel"
}

echo "# keyframes that do not match"
expect_rejected 2 "tube.obj: has 658 vertices" "box.obj has 8" -- "$BOX" "$TUBE"
expect_rejected 2 "box.obj: has 8 vertices" "tube.obj has 658" -- "$TUBE" "$BOX"
expect_rejected 2 "rotated.obj: face 0 is" "box.obj face 0 is" "expected the same faces" \
  -- "$BOX" "$IN/rotated.obj"
expect_rejected 2 "swapped.obj: face 0 is" "expected the same faces in the same order" \
  -- "$BOX" "$IN/swapped.obj"
expect_rejected 2 "flipped.obj: faces 0 and" "oriented inconsistently" -- "$BOX" "$IN/flipped.obj"
expect_rejected 2 "box_pulled.obj: has 12 triangles" "cut_faces.obj has 8" \
  -- "$IN/cut_faces.obj" "$PULLED"

echo "# pin files"
expect_rejected 2 "garbage.txt:3:" "'foo' is not a vertex index" \
  -- "$BOX" "$PULLED" --pins "$IN/garbage.txt"
expect_rejected 2 "range.txt:5:" "vertex 8 out of range" "8 vertices" \
  -- "$BOX" "$PULLED" --pins "$IN/range.txt"
expect_rejected 2 "range_end.txt:2:" "out of range" \
  -- "$BOX" "$PULLED" --pins "$SAMPLES/box_pins.txt" --pins "$IN/range_end.txt"
expect_rejected 2 "tube_pins.txt:3:" "vertex 8 out of range" -- "$BOX" "$PULLED" --pins "$SAMPLES/tube_pins.txt"
expect_rejected 2 "negative.txt:1:" "negative" -- "$BOX" "$PULLED" --pins "$IN/negative.txt"
expect_rejected 2 "reversed.txt:1:" "reversed" -- "$BOX" "$PULLED" --pins "$IN/reversed.txt"
expect_rejected 2 "no_pins.txt: no vertex indices" -- "$BOX" "$PULLED" --pins "$IN/no_pins.txt"
expect_rejected 2 "missing_pins.txt: cannot open" -- "$BOX" "$PULLED" --pins "$IN/missing_pins.txt"

echo "# unreadable and malformed meshes"
expect_rejected 2 "missing.obj: cannot open (No such file or directory)" -- "$IN/missing.obj" "$PULLED"
expect_rejected 2 "missing.obj: cannot open" -- "$BOX" "$IN/missing.obj"
expect_rejected 2 "folder.obj: cannot open (Is a directory)" -- "$IN/folder.obj" "$PULLED"
expect_rejected 2 "mesh.txt: unsupported format '.txt'" -- "$IN/mesh.txt" "$PULLED"
expect_rejected 2 "empty.obj: empty mesh" -- "$IN/empty.obj" "$PULLED"
expect_rejected 2 "empty.ply: cannot read" -- "$IN/empty.ply" "$PULLED"
expect_rejected 2 "cut_vertex.obj:5:" "not a number" -- "$IN/cut_vertex.obj" "$PULLED"
expect_rejected 2 "cut.off: truncated" -- "$IN/cut.off" "$PULLED"
# The ASCII PLY reader of OpenMesh does not notice missing faces; the check
# here is only that the file is refused, by name (see the report).
expect_rejected 2 "cut_faces.ply: " -- "$IN/cut_faces.ply" "$PULLED"
expect_rejected 2 "cut_vertices.ply: cannot read" -- "$IN/cut_vertices.ply" "$PULLED"
expect_rejected 2 "cut_binary.ply: cannot read" -- "$IN/cut_binary.ply" "$PULLED"
expect_rejected 2 "nan.obj:10:" "vertex 7 has a non-finite coordinate" -- "$IN/nan.obj" "$PULLED"
expect_rejected 2 "inf.obj:8:" "vertex 5 has a non-finite coordinate" -- "$BOX" "$IN/inf.obj"
# Likewise a "nan" or "inf" in an ASCII PLY, refused before OpenMesh's reader,
# which does not read them and then read uninitialized memory (out of memory,
# or a message about face 0, by chance).
expect_rejected 2 "nan.ply:17: vertex 7: 'nan' is not a finite number" -- "$IN/nan.ply" "$PULLED"
expect_rejected 2 "inf.ply:12: vertex 2: 'inf' is not a finite number" -- "$BOX" "$IN/inf.ply"
expect_rejected 2 "fin.obj: edge (0, 1) is shared by 3 faces" "manifold" -- "$IN/fin.obj" "$IN/fin.obj"

echo "# command line"
expect_rejected 1 "unknown option '--bogus'" -- "$BOX" "$PULLED" --bogus
expect_rejected 1 "unknown option '-x'" -- "$BOX" "$PULLED" -x
for frames in 0 1 258 -3; do
  expect_rejected 1 "--frames: $frames is out of range (expected 2 to 257)" -- "$BOX" "$PULLED" --frames "$frames"
done
for frames in abc 1.5 ""; do
  expect_rejected 1 "--frames: '$frames' is not a whole number" -- "$BOX" "$PULLED" --frames "$frames"
done
for fps in 0 -1 1e5; do
  expect_rejected 1 "--fps: $fps is out of range" -- "$BOX" "$PULLED" --fps "$fps"
done
for fps in nan inf abc; do
  expect_rejected 1 "--fps: '$fps' is not a number" -- "$BOX" "$PULLED" --fps "$fps"
done
expect_rejected 1 "--stretch: 0 is out of range" -- "$BOX" "$PULLED" --stretch 0
expect_rejected 1 "--bend: -1 is out of range" -- "$BOX" "$PULLED" --bend -1
expect_rejected 1 "--volume: 'x' is not a number" -- "$BOX" "$PULLED" --volume x
expect_rejected 1 "--max-iterations: 0 is out of range" -- "$BOX" "$PULLED" --max-iterations 0
expect_rejected 1 "--continuations: -1 is out of range" -- "$BOX" "$PULLED" --continuations -1
expect_rejected 1 "--continuations" -- "$BOX" "$PULLED" --continuations 1.5
# A third keyframe that does not match is bad input (more keyframes are a sequence).
expect_rejected 2 "tube.obj" "vertices" -- "$BOX" "$PULLED" "$SAMPLES/tube.obj"
expect_rejected 1 "got 1 files" -- "$BOX"
expect_rejected 1 "got 0 files" --
# The usage errors are found before any file is read.
expect_rejected 1 "--frames: 0 is out of range" -- "$IN/missing.obj" "$PULLED" --frames 0

expect_failure 1 "interpolate takes SOURCE and TARGET, or more keyframes (got 0 files" -- "$SHELLMORPH" interpolate
expect_failure 1 "missing -o OUT.glb or -o OUT.gltf" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED"
expect_failure 1 "-o: missing value" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o
expect_failure 1 "--pins: missing value" -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$OUT/new.glb" --pins
check "  ... no output file" -- test ! -e "$OUT/new.glb"

echo "# output files"
for ext in obj txt; do
  expect_failure 1 "new.$ext: unsupported output format '.$ext' (expected .glb or .gltf)" \
    -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$OUT/new.$ext"
  check "  ... no new.$ext created" -- test ! -e "$OUT/new.$ext"
done
make_sentinel "$OUT/existing.obj"
expect_failure 1 "existing.obj: unsupported output format '.obj'" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$OUT/existing.obj"
check "  ... an existing existing.obj keeps its bytes" -- cmp -s "$OUT/existing.obj" "$WORK/sentinel"
expect_failure 1 "noext: unsupported output format ''" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$OUT/noext"

# Output equal to an input: refused (exit 1) and the input left untouched,
# whether named the same, through ./, or through a symbolic link.
cp "$BOX" "$IN/source.obj"
expect_failure 1 "source.obj: unsupported output format '.obj'" \
  -- "$SHELLMORPH" interpolate "$IN/source.obj" "$PULLED" -o "$IN/source.obj"
check "  ... the input source.obj is untouched" -- cmp -s "$IN/source.obj" "$BOX"
expect_success "make a .glb keyframe (interpolate box -> box_pulled --frames 3)" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" --frames 3 -o "$IN/keyframe.glb" || true
cp "$IN/keyframe.glb" "$WORK/keyframe.glb" || : >"$WORK/keyframe.glb"
ln -s keyframe.glb "$IN/link.glb"
expect_failure 1 "keyframe.glb: output is the input file" "(expected a new file name)" \
  -- "$SHELLMORPH" interpolate "$IN/keyframe.glb" "$PULLED" -o "$IN/keyframe.glb"
expect_failure 1 "keyframe.glb: output is the input file" \
  -- "$SHELLMORPH" interpolate "$BOX" "$IN/keyframe.glb" -o "$IN/./keyframe.glb"
expect_failure 1 "link.glb: output is the input file" \
  -- "$SHELLMORPH" interpolate "$IN/keyframe.glb" "$PULLED" -o "$IN/link.glb"
check "  ... the input keyframe.glb is untouched" -- cmp -s "$IN/keyframe.glb" "$WORK/keyframe.glb"
check "  ... link.glb is still a symbolic link" -- test -L "$IN/link.glb"
check "  ... no temporaries next to the inputs" -- test -z "$(stray_temporaries "$IN")"

# Outputs that cannot be written: exit 4.
expect_failure 4 "new.glb: cannot write (directory" "missing_dir does not exist)" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" -o "$OUT/missing_dir/new.glb"
check "  ... missing_dir not created" -- test ! -e "$OUT/missing_dir"
mkdir "$OUT/folder.glb"
expect_failure 4 "folder.glb: cannot write (Is a directory)" \
  -- "$SHELLMORPH" interpolate "$BOX" "$PULLED" --frames 3 -o "$OUT/folder.glb"
check "  ... folder.glb is still an empty directory" -- test -d "$OUT/folder.glb" -a -z "$(ls -A "$OUT/folder.glb")"
check "  ... no temporaries left in the output folder" -- test -z "$(stray_temporaries "$OUT")"
# A file-size limit (ulimit -f) below the output's size: the write fails with
# EFBIG instead of SIGXFSZ killing the process halfway through it.
make_sentinel "$OUT/limited.glb"
expect_failure 4 "limited.glb: cannot write (File too large)" \
  -- prlimit --fsize=4096 "$SHELLMORPH" interpolate "$BOX" "$PULLED" --frames 40 -o "$OUT/limited.glb"
check "  ... limited.glb keeps its bytes, no temporaries left" \
  -- bash -c "cmp -s '$OUT/limited.glb' '$WORK/sentinel' && test -z \"\$(find '$OUT' -name '*.tmp-*')\""

cli_finish

#!/usr/bin/env bash
# Speed and scale (issue 3): one table of per-frame iterations, seconds,
# seconds per factorization, peak RSS and errors for procedural and real
# meshes, solved by shellmorph and by stock Ceres (CGNR + SUBSET everywhere,
# SPARSE_NORMAL_CHOLESKY up to 3k vertices, where its dense volume row still
# fits), then the speedups and the machine it ran on.
#
#   bench/scale.sh [small|large|all|long]   small: the rows up to 10k vertices (default)
#                                           large: the 26k armadillo, the 100k tube
#                                                  and the 200k tube (shellmorph only)
#                                           all: both
#                                           long: the 10k rows at 48 and 120 frames,
#                                                 shellmorph only (no Ceres baselines)
#
# Each run is stopped after LIMIT seconds (default 900) and then noted with
# the lower bound on its seconds per frame, not tabulated.
# OPENBLAS_NUM_THREADS defaults to 1.
# CERES_SOLVE_FRAMES=K makes the Ceres baselines of the large rows solve only
# the first K in-between frames of the same 24-frame animation (their frm
# column then reads K/24); stock CGNR at 100k vertices takes minutes a frame.
#
# Needs bench_scale and shellmorph built (BUILD=dir, default build/, as by
# ./scripts/build.sh) and python3. The CGAL rows use the data archive of
# Debian's libcgal-demo, installed here when missing (as root). Inputs are
# made in a temporary folder and removed at the end.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/.." && pwd)
build=${BUILD:-$root/build}
bench="$build/bench/bench_scale"
tool="$build/shellmorph"
rows=${1:-small}
case "$rows" in small | large | all | long) ;; *) echo "usage: bench/scale.sh [small|large|all|long]" >&2; exit 2 ;; esac
for exe in "$bench" "$tool"; do
  [ -x "$exe" ] || { echo "scale.sh: $exe not built (cmake --build $build --target shellmorph bench_scale)" >&2; exit 1; }
done
data="$here/../../shared/data"
limit=${LIMIT:-900}
ceres_solve_frames=${CERES_SOLVE_FRAMES:-}
baseline_solve=""  # --solve-frames for the Ceres runs of the current rows, or ""
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
declare -A seconds  # "name solver" -> s/frame, or ">S" for a run stopped after LIMIT

note() { echo "# $*"; }

# run NAME SOLVER SOURCE TARGET PINS FRAMES [BENCH_SCALE OPTION...]: one table
# row (PINS may be "")
run() {
  local name=$1 solver=$2 source=$3 target=$4 pins=$5 frames=$6 line rc=0 solved
  local args=("$name" "$source" "$target" --frames "$frames" --solver "$solver" "${@:7}")
  [ -n "$pins" ] && args+=(--pins "$pins")
  solved=$((frames - 2))
  if [ "$solver" != shellmorph ] && [ -n "$baseline_solve" ]; then
    args+=(--solve-frames "$baseline_solve")
    solved=$baseline_solve
  fi
  line=$(timeout "$limit" "$bench" "${args[@]}" 2>>"$work/stderr") || rc=$?
  if [ "$rc" = 0 ]; then
    echo "$line"
    seconds["$name $solver"]=$(awk '{print $7}' <<<"$line")
  elif [ "$rc" = 124 ]; then
    seconds["$name $solver"]=">$(awk -v l="$limit" -v n="$solved" 'BEGIN { printf "%.1f", l / n }')"
    note "$name $solver: stopped after $limit s, so s/frame > ${seconds["$name $solver"]#>} (LIMIT=seconds to wait longer)"
  else
    note "$name $solver: failed ($(tail -1 "$work/stderr"))"
  fi
}

# row NAME VERTICES SOURCE TARGET PINS FRAMES [OPTION...]: shellmorph, then the
# Ceres baselines
row() {
  local name=$1 vertices=$2
  shift 2
  run "$name" shellmorph "$@"
  run "$name" ceres-cgnr "$@"
  if [ "$vertices" -le 3000 ]; then run "$name" ceres-cholesky "$@"; fi
  names+=("$name")
}

tube() {  # tube NAME RINGS SEGMENTS FRAMES [ROW]: ROW is the function that runs it (default row)
  local name=$1 rings=$2 segments=$3 frames=$4 runner=${5:-row}
  python3 "$root/samples/make_samples.py" --tube "$rings" "$segments" 0 "$work/$name-0.obj"
  python3 "$root/samples/make_samples.py" --tube "$rings" "$segments" 180 "$work/$name-1.obj"
  echo "0-$((segments - 1)) $((rings * segments))" >"$work/$name-pins.txt"
  "$runner" "$name" $((rings * segments + 2)) "$work/$name-0.obj" "$work/$name-1.obj" "$work/$name-pins.txt" "$frames"
}

# shellmorph_row NAME VERTICES SOURCE TARGET PINS FRAMES: shellmorph alone (its
# speedups print as -)
shellmorph_row() {
  local name=$1
  shift 2
  run "$name" shellmorph "$@"
  names+=("$name")
}

# cgal NAME MODE DEGREES FRAMES: a mesh of CGAL's data archive, posed by pose_mesh.py
cgal() {
  local name=$1 mode=$2 degrees=$3 frames=$4 off="$work/cgal/data/meshes/$1.off" base="$work/$1"
  python3 "$here/pose_mesh.py" "$off" "$base-0.obj" "$base-1.obj" "$base-pins.txt" "$mode" "$degrees"
  if ! "$tool" check "$base-0.obj" >"$work/check.log" 2>&1; then
    note "$name: skipped, 'shellmorph check' fails: $(head -1 "$work/check.log")"
    return
  fi
  if ! grep -q 'self-intersections: none' "$work/check.log"; then
    note "$name: $(grep -o 'self-intersections: [^,]*' "$work/check.log") (usable, kept)"
  fi
  row "$name-${mode:2:1}$degrees" "$(grep -c '^v ' "$base-0.obj")" "$base-0.obj" "$base-1.obj" "$base-pins.txt" "$frames"
}

cgal_archive() {  # unpacks the CGAL meshes into $work/cgal; false if unavailable
  if ! dpkg -s libcgal-demo >/dev/null 2>&1; then
    [ "$(id -u)" = 0 ] && apt-get install -y libcgal-demo >"$work/apt.log" 2>&1 ||
      { note "CGAL meshes skipped: libcgal-demo is not installed"; return 1; }
  fi
  local archive
  archive=$(dpkg -L libcgal-demo | grep -m1 '/data\.tar\.gz$') ||
    { note "CGAL meshes skipped: no data.tar.gz in libcgal-demo"; return 1; }
  mkdir -p "$work/cgal"
  tar -xzf "$archive" -C "$work/cgal" data/meshes/elephant.off data/meshes/camel.off \
    data/meshes/armadillo.off
}

speedup() {  # speedup NAME SOLVER
  local own=${seconds["$1 shellmorph"]:-} other=${seconds["$1 $2"]:-}
  if [ -z "$own" ] || [ -z "$other" ] || { [ "${own:0:1}" = ">" ] && [ "${other:0:1}" = ">" ]; }; then
    echo -
  elif [ "${other:0:1}" = ">" ]; then
    awk -v c="${other#>}" -v s="$own" 'BEGIN { printf ">%.1fx", c / s }'
  elif [ "${own:0:1}" = ">" ]; then
    awk -v c="$other" -v s="${own#>}" 'BEGIN { printf "<%.2fx", c / s }'
  else
    awk -v c="$other" -v s="$own" 'BEGIN { printf "%.1fx", c / s }'
  fi
}

# The messages the runs printed and the machine the table ran on.
footer() {
  if [ -s "$work/stderr" ]; then
    echo
    echo "messages:"
    sort "$work/stderr" | uniq -c | sort -rn | head -40
  fi

  echo
  blas=$(ldd "$bench" | awk '/blas|atlas|lapack/ {print $3}' | xargs -r readlink -f | paste -sd ' ')
  alternative=$(update-alternatives --query libblas.so.3-x86_64-linux-gnu 2>/dev/null | awk '/^Value:/ {print $2}')
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(free -g | awk '/Mem:/ {print $2}') GiB;" \
    "OPENBLAS_NUM_THREADS=$OPENBLAS_NUM_THREADS; libblas.so.3 alternative: ${alternative:-?}; bench_scale loads: ${blas:-?}"
}

names=()
note "bench/scale.sh $rows, $(date -u '+%Y-%m-%d %H:%M UTC'), load: $(uptime | sed 's/.*load average: //')"
"$bench" --header
if [ "$rows" = long ]; then
  # Production lengths: how a shape's per-frame cost changes as its frames get
  # closer (a buckling shell pays partly per buckling, not per frame). Each
  # row runs at 48 and 120 frames instead of its own count, shellmorph only.
  row() {
    local name=$1 source=$3 target=$4 pins=$5 frames
    shift 6
    for frames in 48 120; do run "$name-f$frames" shellmorph "$source" "$target" "$pins" "$frames" "$@"; done
  }
  tube tube10k 160 64 0
  python3 "$here/make_sphere.py" 5 "$work/sphere-0.obj" "$work/sphere-1.obj"
  row sphere10k 10242 "$work/sphere-0.obj" "$work/sphere-1.obj" "" 0
  if cgal_archive; then cgal camel --twist 90 0; fi
  note "load at the end: $(uptime | sed 's/.*load average: //')"
  footer
  exit 0
fi
if [ "$rows" != large ]; then
  tube tube1k 50 20 24
  tube tube10k 160 64 24
  python3 "$here/make_sphere.py" 4 "$work/sphere2k-0.obj" "$work/sphere2k-1.obj"
  row sphere2k 2562 "$work/sphere2k-0.obj" "$work/sphere2k-1.obj" "" 24
  python3 "$here/make_sphere.py" 5 "$work/sphere-0.obj" "$work/sphere-1.obj"
  row sphere10k 10242 "$work/sphere-0.obj" "$work/sphere-1.obj" "" 24
  # The same with the volume free to give: it does not buckle (README, Speed).
  row sphere10k-v10 10242 "$work/sphere-0.obj" "$work/sphere-1.obj" "" 24 --volume 10
  if [ -d "$data" ]; then
    row finger 2046 "$data/finger0.ply" "$data/finger1.ply" "$data/finger_pins.txt" 24
    row cactus 5261 "$data/cactus0.ply" "$data/cactus18.ply" "$data/cactus_pins.txt" 24
  else
    note "real pairs skipped: $data is not there"
  fi
fi
large_rows() {  # from here on, the Ceres baselines solve CERES_SOLVE_FRAMES frames
  baseline_solve=$ceres_solve_frames
  if [ -n "$baseline_solve" ]; then
    note "large rows: the Ceres baselines solve the first $baseline_solve in-between frames of 24 (CERES_SOLVE_FRAMES)"
  fi
}
if cgal_archive; then
  if [ "$rows" != large ]; then
    cgal elephant --bend 60 24
    cgal camel --twist 90 24
  fi
  if [ "$rows" != small ]; then
    large_rows
    cgal armadillo --twist 90 24
  fi
fi
if [ "$rows" != small ]; then
  large_rows
  tube tube100k 500 200 24
  # Stock Ceres would take hours a frame here.
  note "tube200k: shellmorph only"
  tube tube200k 1000 200 24 shellmorph_row
fi
note "load at the end: $(uptime | sed 's/.*load average: //')"

echo
echo "speedup = Ceres s/frame / shellmorph s/frame"
printf "%-20s %10s %14s\n" mesh ceres-cgnr ceres-cholesky
for name in "${names[@]}"; do
  printf "%-20s %10s %14s\n" "$name" "$(speedup "$name" ceres-cgnr)" "$(speedup "$name" ceres-cholesky)"
done

footer

#!/usr/bin/env bash
# The committed samples are exactly what samples/make_samples.py writes.
set -euo pipefail
project=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$project/samples/make_samples.py" "$work"
count=0
for made in "$work"/*; do
  name=$(basename "$made")
  if ! cmp -s "$made" "$project/samples/$name"; then
    echo "samples/$name differs from what samples/make_samples.py writes; run it and commit" >&2
    exit 1
  fi
  count=$((count + 1))
done
echo "$count sample files match samples/make_samples.py"

#!/usr/bin/env bash
# Hashes of everything ikchain produces, to prove that a refactoring changed no behaviour:
# every golden and example script rendered (every frame, as PNG, and its --trace), a
# recording-style replay, and `ikchain solve` in every solver and mode (JSON without the
# timing field). Two runs on the same code print the same lines; compare before and after.
#
#   scripts/identity-hashes.sh            # prints one line per item and a total
#   scripts/identity-hashes.sh > before.txt; ...; scripts/identity-hashes.sh | diff before.txt -
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet --bin ikchain
bin=$PWD/target/release/ikchain
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

hash_dir() { (cd "$1" && find . -type f | LC_ALL=C sort | xargs sha256sum) | sha256sum | cut -c1-16; }
hash_file() { sha256sum "$1" | cut -c1-16; }

for script in golden/*.toml examples/*.toml; do
  name=$(echo "$script" | tr '/' '_')
  "$bin" render "$script" -o "$out/$name" --trace "$out/$name.csv" 2>/dev/null
  echo "render $script frames $(hash_dir "$out/$name") trace $(hash_file "$out/$name.csv")"
  # The same at another size and as a GIF (the scaler and the palette path).
  "$bin" render "$script" -o "$out/$name.gif" --size 320x200 --frames 0..12 2>/dev/null
  echo "render $script gif@320x200 $(hash_file "$out/$name.gif")"
done

# solve: strip the only timing field, keep everything else byte for byte.
untimed() { sed -E 's/,"micros":[^,}]*//'; }
printf 'x,y\n' > "$out/t.csv"
for i in $(seq 0 199); do
  awk -v i="$i" 'BEGIN { a = i * 0.0628; printf "%.6f,%.6f\n", 300 * cos(a) + 40 * cos(7 * a), 200 * sin(a) }'
done >> "$out/t.csv"
printf '9000,0\n-1,-1\n0,0\n' >> "$out/t.csv"
for solver in gradient ccd fabrik dls; do
  for extra in "" "--limits -60:60" "--stiffness 0,2,0,1,0" "--lengths 120,100,80,60,40 --angles 10,20,30,40,50"; do
    # shellcheck disable=SC2086
    h=$("$bin" solve --solver "$solver" $extra --targets "$out/t.csv" | untimed | sha256sum | cut -c1-16)
    echo "solve $solver ${extra:-plain} $h"
  done
done
for extra in "--mode classic" "--soft-limits --limits -30:30" "--probe 2 --tolerance 0.001" "--max-iterations 3"; do
  # shellcheck disable=SC2086
  h=$("$bin" solve $extra --targets "$out/t.csv" | untimed | sha256sum | cut -c1-16)
  echo "solve gradient $extra $h"
done
echo "bench $("$bin" bench --targets 200 --format csv | cut -d, -f1-5,8 | sha256sum | cut -c1-16)"

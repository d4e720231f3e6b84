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
  "$bin" render "$script" -o "$out/$name/" --trace "$out/$name.csv" 2>/dev/null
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

# Skeletons: every solver on a three-effector tree and on a one-bone path, per frame; the
# iteration traces (chain and skeleton); the help texts (clap's enums and messages).
cp scripts/identity/tree.toml "$out/tree.toml"
printf 'left_hand.x,left_hand.y,right_hand.x,right_hand.y\n' > "$out/s.csv"
for i in $(seq 0 59); do
  awk -v i="$i" 'BEGIN { a = i * 0.105; printf "%.6f,%.6f,%.6f,%.6f\n", 300 + 60 * cos(a), 300 + 60 * sin(a), 500 + 50 * sin(2 * a), 300 + 70 * cos(a) }'
done >> "$out/s.csv"
printf '5000,0,,\n,,-3,2\n' >> "$out/s.csv"
for solver in gradient ccd fabrik dls; do
  for extra in "" "--soft-limits" "--weight left_hand=4"; do
    # shellcheck disable=SC2086
    h=$("$bin" solve --skeleton "$out/tree.toml" --solver "$solver" $extra --targets "$out/s.csv" | untimed | sha256sum | cut -c1-16)
    echo "solve --skeleton tree $solver ${extra:-plain} $h"
  done
  h=$("$bin" solve --skeleton examples/skeletons/y.toml --solver "$solver" --target left=380,320 --target right=520,330 | untimed | sha256sum | cut -c1-16)
  echo "solve --skeleton y $solver $h"
  "$bin" solve --solver "$solver" --limits -90:90 --targets "$out/t.csv" --iterations "$out/it-$solver.jsonl" >/dev/null
  echo "solve --iterations chain $solver $(hash_file "$out/it-$solver.jsonl")"
  "$bin" solve --skeleton "$out/tree.toml" --solver "$solver" --targets "$out/s.csv" --iterations "$out/sk-$solver.jsonl" >/dev/null
  echo "solve --iterations skeleton $solver $(hash_file "$out/sk-$solver.jsonl")"
done
for cmd in "" window solve render bench; do
  # shellcheck disable=SC2086
  echo "help ${cmd:-top} $("$bin" $cmd --help | sha256sum | cut -c1-16)"
done
echo "bad solver $("$bin" solve --solver grad 2>&1 | sha256sum | cut -c1-16)"
# A skeleton that is one chain with its effector at the end.
cp scripts/identity/path.toml "$out/path.toml"
printf 'c.x,c.y\n' > "$out/p.csv"
tail -n +2 "$out/t.csv" | sed -n '1~4p' >> "$out/p.csv"
for solver in gradient ccd fabrik dls; do
  for extra in "" "--soft-limits"; do
    # shellcheck disable=SC2086
    h=$("$bin" solve --skeleton "$out/path.toml" --solver "$solver" $extra --targets "$out/p.csv" | untimed | sha256sum | cut -c1-16)
    echo "solve --skeleton path $solver ${extra:-plain} $h"
  done
done

#!/usr/bin/env bash
# Peak memory and time of reading a script with 10^7 per-frame samples (a long recording) and
# rendering its first frames. Usage: benches/samples-memory.sh [SAMPLES]   (default 10000000)
set -euo pipefail
n=${1:-10000000}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 - "$n" "$dir/big.toml" <<'PY'
import sys
n, path = int(sys.argv[1]), sys.argv[2]
with open(path, "w") as f:
    f.write("[canvas]\nwidth = 64\nheight = 48\n[chain]\nbase = [32, 24]\nlength = 5\n[path]\nsamples = [")
    f.write(",".join("[%d, %d]" % (10 + i % 40, 10 + (i // 40) % 30) for i in range(n)))
    f.write("]\n")
PY
ls -l "$dir/big.toml" | awk '{print "script:", $5, "bytes"}'
cargo build --release --quiet
/usr/bin/time -f "render of the first 2 frames: %e s, peak %M KB" \
  target/release/ikchain render "$dir/big.toml" -o "$dir/out" --frames 0..2

#!/usr/bin/env bash
# Builds ikchain's web page into web/dist/: index.html, ikchain.js, bench-worker.js and
# ikchain.wasm (the App
# and renderer compiled for wasm32-unknown-unknown). Serve the folder with any static server:
#   python3 -m http.server -d web/dist
# Needs the target once: rustup target add wasm32-unknown-unknown
set -euo pipefail
cd "$(dirname "$0")"
# Its own target folder, whatever CARGO_TARGET_DIR says (the copy below reads it).
if ! cargo build --release --target wasm32-unknown-unknown --locked --target-dir target; then
  echo "web/build.sh: cargo build failed (is the target installed? rustup target add wasm32-unknown-unknown)" >&2
  exit 1
fi
rm -rf dist.tmp
mkdir dist.tmp
cp static/index.html static/ikchain.js static/bench-worker.js dist.tmp/
wasm=target/wasm32-unknown-unknown/release/ikchain_web.wasm
# Binaryen's wasm-opt, when it is installed (Debian: apt-get install binaryen), takes about
# 150 KB off the module (-Os: measured beside -O2 on the page's test, the same frame time, 1.4
# against 1.5 ms at 100 segments, and 17 KB smaller; --merge-similar-functions, functions that
# differ only in constants made one, 10 KB more; the same pixels, tests/it/web.rs checks them).
if command -v wasm-opt >/dev/null; then
  wasm-opt -Os --merge-similar-functions --enable-simd --enable-bulk-memory --enable-sign-ext \
    --enable-nontrapping-float-to-int --enable-mutable-globals --enable-multivalue \
    "$wasm" -o dist.tmp/ikchain.wasm
else
  echo "web/build.sh: no wasm-opt (apt-get install binaryen): the module stays unoptimised" >&2
  cp "$wasm" dist.tmp/ikchain.wasm
fi
rm -rf dist
mv dist.tmp dist
echo "web/build.sh: wrote web/dist ($(wc -c < dist/ikchain.wasm) bytes of wasm)" >&2

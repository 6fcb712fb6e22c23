#!/usr/bin/env bash
# Builds the libFuzzer target on the serial frame parser (fuzz/frame_parser_fuzz.cpp) with Debian's clang-14
# (-fsanitize=fuzzer,address,undefined) and runs it for a bounded time. Exits non-zero on a crash, a sanitizer report
# or a build failure.
#   scripts/run_fuzz.sh [SECONDS]   (default 30; env CA_FUZZ_DIR overrides the work directory)
set -euo pipefail
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_TO_RUN="${1:-30}"
WORK="${CA_FUZZ_DIR:-/tmp/ca_fuzz_$(id -u)_$(basename "$REPO_DIR")_$(printf %s "$REPO_DIR" | md5sum | cut -c1-8)}"
CXX="${CA_FUZZ_CXX:-clang++-14}"
command -v "$CXX" >/dev/null || { echo "[fuzz] $CXX not found (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; }
mkdir -p "$WORK/corpus"
echo "[fuzz] building $WORK/frame_parser_fuzz with $CXX"
"$CXX" -std=c++17 -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$REPO_DIR/include" "$REPO_DIR/fuzz/frame_parser_fuzz.cpp" "$REPO_DIR/src/core/motor_protocol.cpp" \
  -o "$WORK/frame_parser_fuzz"
# Seed corpus: a few valid frames (so that the fuzzer starts from the interesting part of the input space).
if [ -z "$(ls -A "$WORK/corpus")" ]; then
  printf '\x07\xa5\x5a\x02\x01\x00\x00' > "$WORK/corpus/enable_bad_crc"
  printf '\x01\xa5\x5a\x81\x00\x08\x00\x00\x00\x00\x00\x01\x00\x00\x00\x00\x00' > "$WORK/corpus/state_empty_bad_crc"
fi
echo "[fuzz] running for ${SECONDS_TO_RUN} s"
cd "$WORK"
set +e
./frame_parser_fuzz -max_total_time="$SECONDS_TO_RUN" -max_len=4096 -timeout=10 -print_final_stats=1 corpus > fuzz.log 2>&1
rc=$?
set -e
tail -n 15 fuzz.log
if [ $rc -ne 0 ]; then
  echo "[fuzz] FAILED (exit $rc): see $WORK/fuzz.log and the crash-* file in $WORK" >&2
  exit 1
fi
echo "[fuzz] ok: no crash in ${SECONDS_TO_RUN} s"

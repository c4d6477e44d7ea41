#!/usr/bin/env bash
# The kernel's logarithms are vectorized in every instruction-set build: each wrapper (OnBaseline,
# OnAvx2, OnAvx512 in kernel.cc, instantiated for the double and the float kernel) calls glibc's
# vector log/log1p of its own width (libmvec names _ZGV<isa>N<lanes>v_<fn>: b = SSE2,
# d = AVX2, e = AVX-512) and never the scalar ones. A change that defeats the vectorizer fails
# here, not as a slower benchmark nobody reads.
#   kernel_vectorized.sh path/to/libuavsec.a
set -euo pipefail
lib=$1
calls=$(objdump -dr --no-show-raw-insn "$lib" | c++filt | awk '
  /^[0-9a-f]+ <.*>:$/ { fn = $0; next }
  /R_X86_64_PLT32/ && fn ~ /::On(Baseline|Avx2|Avx512)</ {
    match(fn, /::On(Baseline|Avx2|Avx512)</)
    sym = $NF; sub(/-0x4$/, "", sym)
    if (sym ~ /^(_ZGV|log)/) print substr(fn, RSTART + 2, RLENGTH - 3), sym
  }' | sort -u)
status=0
expect() {  # wrapper, then every vector function it must call
  local wrapper=$1
  shift
  for sym in "$@"; do
    if ! grep -qx "$wrapper $sym" <<<"$calls"; then
      echo "FAIL: $wrapper does not call $sym"
      status=1
    fi
  done
  if grep -E "^$wrapper (log|log1p|logf|log1pf)$" <<<"$calls"; then
    echo "FAIL: $wrapper calls a scalar logarithm"
    status=1
  fi
}
expect OnBaseline _ZGVbN2v_log _ZGVbN2v_log1p _ZGVbN4v_logf _ZGVbN4v_log1pf
expect OnAvx2 _ZGVdN4v_log _ZGVdN4v_log1p _ZGVdN8v_logf _ZGVdN8v_log1pf
expect OnAvx512 _ZGVeN8v_log _ZGVeN8v_log1p _ZGVeN16v_logf _ZGVeN16v_log1pf
if [[ $status == 0 ]]; then
  echo "every kernel build calls its own vector logarithms:"
  echo "$calls"
fi
exit $status

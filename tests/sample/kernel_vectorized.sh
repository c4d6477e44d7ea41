#!/usr/bin/env bash
# The kernels' transcendental functions are vectorized in every instruction-set build: each
# wrapper (OnBaseline, OnAvx2, OnAvx512 in kernel.cc, instantiated for the double and the float
# kernel; TruthOnBaseline, TruthOnAvx2, TruthOnAvx512 in truth_kernel.cc) calls glibc's vector
# functions of its own width (libmvec names _ZGV<isa>N<lanes>v_<fn>: b = SSE2, d = AVX2,
# e = AVX-512) and never the scalar ones; the truth kernel's square roots (Rician) are packed
# sqrtpd instructions of the same width. A change that defeats the vectorizer fails here, not as
# a slower benchmark nobody reads.
#   kernel_vectorized.sh path/to/libuavsec.a
set -euo pipefail
lib=$1
disassembly=$(objdump -dr --no-show-raw-insn "$lib" | c++filt)
# "wrapper symbol" for every call from a wrapper to a math function, scalar or vector.
calls=$(awk '
  /^[0-9a-f]+ <.*>:$/ { fn = $0; next }
  /R_X86_64_PLT32/ && fn ~ /::(Truth)?On(Baseline|Avx2|Avx512)</ {
    match(fn, /::(Truth)?On(Baseline|Avx2|Avx512)</)
    sym = $NF; sub(/-0x4$/, "", sym)
    if (sym ~ /^(_ZGV|log|cos|sin|sqrt|exp|pow)/) print substr(fn, RSTART + 2, RLENGTH - 3), sym
  }' <<<"$disassembly" | sort -u)
# "wrapper register" for every packed square root in a truth wrapper.
roots=$(awk '
  /^[0-9a-f]+ <.*>:$/ { fn = $0; next }
  fn ~ /::TruthOn(Baseline|Avx2|Avx512)</ && $2 ~ /^v?sqrtpd$/ {
    match(fn, /::TruthOn(Baseline|Avx2|Avx512)</)
    reg = $3; sub(/,.*/, "", reg); sub(/[0-9]+$/, "", reg)
    print substr(fn, RSTART + 2, RLENGTH - 3), reg
  }' <<<"$disassembly" | sort -u)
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
  if grep -E "^$wrapper (log|log1p|logf|log1pf|cos|sin|sincos|sqrt|exp|pow)$" <<<"$calls"; then
    echo "FAIL: $wrapper calls a scalar math function"
    status=1
  fi
}
expect_roots() {  # truth wrapper, register class of its packed square roots
  if ! grep -qx "$1 $2" <<<"$roots"; then
    echo "FAIL: $1 has no sqrtpd on $2 registers"
    status=1
  fi
}
expect OnBaseline _ZGVbN2v_log _ZGVbN2v_log1p _ZGVbN4v_logf _ZGVbN4v_log1pf
expect OnAvx2 _ZGVdN4v_log _ZGVdN4v_log1p _ZGVdN8v_logf _ZGVdN8v_log1pf
expect OnAvx512 _ZGVeN8v_log _ZGVeN8v_log1p _ZGVeN16v_logf _ZGVeN16v_log1pf
expect TruthOnBaseline _ZGVbN2v_log _ZGVbN2v_log1p _ZGVbN2v_cos
expect TruthOnAvx2 _ZGVdN4v_log _ZGVdN4v_log1p _ZGVdN4v_cos
expect TruthOnAvx512 _ZGVeN8v_log _ZGVeN8v_log1p _ZGVeN8v_cos
expect_roots TruthOnBaseline %xmm
expect_roots TruthOnAvx2 %ymm
expect_roots TruthOnAvx512 %zmm
if [[ $status == 0 ]]; then
  echo "every kernel build calls its own vector functions:"
  echo "$calls"
  echo "$roots"
fi
exit $status

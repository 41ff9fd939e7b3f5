#!/bin/sh
# qemu_nehalem.sh DILATO WORK — the default (portable) binary runs on an old x86-64: a
# 60-grain scene (rain-in, relaxation, 2 cycles) under `qemu-x86_64 -cpu Nehalem` (SSE4.2,
# no AVX: the CPU of an old cluster node) ends in a checkpoint bit-identical to the one
# of the same run on this machine's own kernel path. Skipped (77) without qemu-user (Debian
# package qemu-user, installed by .ci/run) or with a -DDILATO_NATIVE=ON build.
. "$(dirname "$0")/lib.sh"
dilato=$1 work=$2
command -v qemu-x86_64 > /dev/null || dl_skip "no qemu-x86_64 (qemu-user)"
dl_sanitized && dl_skip "sanitizer runtimes do not run under qemu-user"
[ "$("$dilato" --version | sed -n 's/^kernels: //p')" != native ] ||
  dl_skip "a -DDILATO_NATIVE=ON build is not meant to run on another CPU"
dl_workdir "$work"
dl_tiny_scene tiny.cfg 'cycling = { amplitude = 5e-3; steps_per_cycle = 1000; cycles = 2; };' \
  'output = { snapshot_every = 1; checkpoint_every = 1; report_seconds = 0.5; };'
q="qemu-x86_64 -cpu Nehalem"
kern=$($q "$dilato" --version | sed -n 's/^kernels: //p')
echo "qemu_nehalem.sh: under $q the kernels are: $kern"
[ "$kern" = x86-64 ] || fail "expected the x86-64 path"
"$dilato" run tiny.cfg --out host --quiet || fail "run on this machine"
$q "$dilato" run tiny.cfg --out nehalem --quiet
rc=$?
[ $rc -eq 0 ] || fail "the run under $q exited $rc (132 = SIGILL)"
a=$(ls host/restart/ckpt-*.h5 | tail -1) b=$(ls nehalem/restart/ckpt-*.h5 | tail -1)
[ "$(basename "$a")" = "$(basename "$b")" ] || fail "last checkpoints $a, $b"
"$dilato" inspect "$b" | grep -i -E "^ *(step|cycle|hash|state)" | head -5
"$dilato" diff "$a" "$b" || fail "states differ"
echo "qemu_nehalem.sh: ok: bit-identical final state on Nehalem"

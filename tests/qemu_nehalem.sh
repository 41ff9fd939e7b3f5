#!/bin/sh
# qemu_nehalem.sh DILATO WORK — the default (portable) binary runs on an old x86-64: a
# 60-grain scene (rain-in, relaxation, 2 cycles) under `qemu-x86_64 -cpu Nehalem` (SSE4.2,
# no AVX: the CPU of an old cluster node) ends in a checkpoint bit-identical to the one
# of the same run on this machine's own kernel path. Skipped (77) without qemu-user (Debian
# package qemu-user, installed by .ci/run) or with a -DDILATO_NATIVE=ON build.
dilato=$1 work=$2
command -v qemu-x86_64 > /dev/null || { echo "qemu_nehalem.sh: skipped: no qemu-x86_64 (qemu-user)"; exit 77; }
case "$DILATO_SANITIZED" in ON|1|TRUE|YES|on|true|yes)
  echo "qemu_nehalem.sh: skipped: sanitizer runtimes do not run under qemu-user"; exit 77 ;;
esac
if [ "$("$dilato" --version | sed -n 's/^kernels: //p')" = native ]; then
  echo "qemu_nehalem.sh: skipped: a -DDILATO_NATIVE=ON build is not meant to run on another CPU"
  exit 77
fi
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
cat > tiny.cfg <<'CFG'
effects = ["gravity", "normal_damping", "friction", "wall_friction", "drag", "dilation"];
gravity = 9.81;
grains = { count = 60; seed = 5; };
container = { width = 6.0; };
deposition = { batch = 30; settle_ke = 1e-3; relax_steps = 500; max_steps = 200000; };
cycling = { amplitude = 5e-3; steps_per_cycle = 1000; cycles = 2; };
output = { snapshot_every = 1; checkpoint_every = 1; report_seconds = 0.5; };
CFG
q="qemu-x86_64 -cpu Nehalem"
kern=$($q "$dilato" --version | sed -n 's/^kernels: //p')
echo "qemu_nehalem.sh: under $q the kernels are: $kern"
[ "$kern" = x86-64 ] || { echo "qemu_nehalem.sh: FAIL: expected the x86-64 path"; exit 1; }
"$dilato" run tiny.cfg --out host --quiet || { echo "FAIL: run on this machine"; exit 1; }
$q "$dilato" run tiny.cfg --out nehalem --quiet
rc=$?
[ $rc -eq 0 ] || { echo "qemu_nehalem.sh: FAIL: the run under $q exited $rc (132 = SIGILL)"; exit 1; }
a=$(ls host/restart/ckpt-*.h5 | tail -1) b=$(ls nehalem/restart/ckpt-*.h5 | tail -1)
[ "$(basename "$a")" = "$(basename "$b")" ] || { echo "FAIL: last checkpoints $a, $b"; exit 1; }
"$dilato" inspect "$b" | grep -i -E "^ *(step|cycle|hash|state)" | head -5
"$dilato" diff "$a" "$b" || { echo "qemu_nehalem.sh: FAIL: states differ"; exit 1; }
echo "qemu_nehalem.sh: ok: bit-identical final state on Nehalem"

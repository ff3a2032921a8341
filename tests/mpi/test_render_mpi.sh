#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# pnt-render under mpirun (CTest, label mpi). Usage:
#   test_render_mpi.sh identical|resume|kill|startfail|control PNT_RENDER WORKDIR MPIRUN...
# identical: one process and mpirun -np 1..4 give the same image (EXR with
#   AOVs), the same learned grid (bytes) and the same counters;
# resume: a checkpoint written by 2 ranks resumed by 3 gives what one
#   process gives resuming its own checkpoint;
# kill: a rank killed (SIGKILL) mid-render ends every rank, mpirun exits
#   non-zero within seconds, and the last checkpoint still resumes;
# startfail: one rank that cannot start (a missing --load-grid file), or one
#   started with other settings, makes every rank exit 1 before any pass,
#   with a message, and writes nothing (mpirun's MPMD form gives that one
#   rank its own command line);
# control: --nee residual-ratio (a grid with a learned control) under
#   mpirun -np 2, 3 runs and learns what one process learns.
set -u
mode=$1 render=$2 work=$3
shift 3
mpirun=("$@")
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
# 256 px wide at 1 spp: row blocks of 8 rows, 5 blocks dealt to the ranks
common=(--default --width 256 --height 36 --threads 2 --quiet --seed 7 --aov)
fail() { echo "FAIL: $*"; exit 1; }
counters() { grep -o '"\(evaluations\|exceeded\|probes\|discovery_evaluations\|image_passes\|warmup_passes\)": [0-9]*' "$1"; }

case $mode in
identical)
  "$render" "${common[@]}" --passes 5 -o one/img.exr --stats one/s.json || fail "one process"
  for k in 1 2 3 4; do
    "${mpirun[@]}" "$k" "$render" "${common[@]}" --passes 5 -o k$k/img.exr --stats k$k/s.json \
      || fail "mpirun -np $k"
    cmp one/img.exr k$k/img.exr || fail "K=$k: image differs from one process"
    cmp one/img.pntgrid k$k/img.pntgrid || fail "K=$k: learned grid differs from one process"
    [ "$(counters one/s.json)" = "$(counters k$k/s.json)" ] || fail "K=$k: counters differ"
    [ -n "$(counters k$k/s.json)" ] || fail "no counters in stats"
    echo "K=$k: image, grid and counters identical to one process"
  done
  # the scalar tracker claims single rows: the same image too
  "$render" "${common[@]}" --passes 3 --tracker scalar -o s1/img.exr || fail "scalar, one process"
  "${mpirun[@]}" 3 "$render" "${common[@]}" --passes 3 --tracker scalar -o s3/img.exr || fail "scalar, K=3"
  cmp s1/img.exr s3/img.exr || fail "scalar tracker: K=3 image differs from one process"
  cmp s1/img.pntgrid s3/img.pntgrid || fail "scalar tracker: K=3 grid differs from one process"
  echo "scalar tracker, K=3: identical to one process"
  ;;
resume)
  "$render" "${common[@]}" --passes 3 --checkpoint-every 1 -o one/img.exr || fail "one process, 3 passes"
  "$render" "${common[@]}" --passes 6 --checkpoint-every 1 --resume -o one/img.exr || fail "one process, resume"
  "${mpirun[@]}" 2 "$render" "${common[@]}" --passes 3 --checkpoint-every 1 -o k/img.exr || fail "K=2, 3 passes"
  "${mpirun[@]}" 3 "$render" "${common[@]}" --passes 6 --checkpoint-every 1 --resume -o k/img.exr \
    || fail "K=3 resuming K=2's checkpoint"
  cmp one/img.exr k/img.exr || fail "resumed image differs"
  cmp one/img.pntgrid k/img.pntgrid || fail "resumed grid differs"
  # (the checkpoints themselves may differ in the last bits of the indicator
  # history: path lengths summed in another order, as between thread counts)
  echo "resume with another K: identical to one process"
  ;;
kill)
  "${mpirun[@]}" 3 "$render" "${common[@]}" --passes 1000000 --checkpoint-every 1 -o k/img.exr \
    > run.log 2>&1 &
  launcher=$!
  for _ in $(seq 300); do [ -f k/img.ckpt ] && break; sleep 0.1; done
  [ -f k/img.ckpt ] || { kill "$launcher"; fail "no checkpoint after 30 s"; }
  sleep 0.5
  ranks=$(pgrep -P "$launcher" -d ' ' -f "$render")
  victim=$(echo "$ranks" | awk '{print $2}')
  [ -n "$victim" ] || { kill "$launcher"; fail "ranks not found under mpirun (got '$ranks')"; }
  kill -9 "$victim"
  start=$(date +%s)
  # a hang would keep mpirun here: give it 60 s, then fail
  for _ in $(seq 600); do kill -0 "$launcher" 2>/dev/null || break; sleep 0.1; done
  if kill -0 "$launcher" 2>/dev/null; then
    kill -9 "$launcher" $ranks 2>/dev/null
    fail "mpirun still running 60 s after a rank was killed"
  fi
  wait "$launcher"
  rc=$?
  echo "mpirun exited $rc after $(( $(date +%s) - start )) s"
  [ "$rc" -ne 0 ] || fail "mpirun exited 0 after a rank was killed"
  # mpirun may return while the ranks it signalled are still exiting
  for p in $ranks; do
    for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$p" 2>/dev/null && fail "rank process $p still alive 10 s after mpirun exited"
  done
  grep -q "signal 9\|killed\|Killed" run.log || { cat run.log; fail "no message naming the killed rank"; }
  # the last checkpoint is whole: one process resumes it (same --passes, as
  # a resume must; --evals 1 is reached at once, so no pass is added)
  "$render" "${common[@]}" --passes 1000000 --evals 1 --resume -o k/img.exr > resume.log 2>&1 \
    || { cat resume.log; fail "checkpoint after the kill does not resume"; }
  echo "killed rank: every rank ended (rc $rc), checkpoint resumes"
  ;;
startfail)
  args=("${common[@]}" --passes 3)
  "${mpirun[@]}" 1 "$render" "${args[@]}" -o a/img.exr : -np 1 "$render" "${args[@]}" -o a/img.exr \
    --load-grid "$work/missing.pntgrid" : -np 1 "$render" "${args[@]}" -o a/img.exr > a.log 2>&1
  rc=$?
  [ "$rc" -ne 0 ] || fail "a rank failed to start, yet mpirun exited 0"
  grep -q "rank 1: .*missing.pntgrid" a.log || { cat a.log; fail "no message from the failing rank"; }
  [ "$(grep -c "another rank failed to start" a.log)" -eq 2 ] || { cat a.log; fail "ranks 0 and 2 did not say why they stop"; }
  [ ! -e a/img.exr ] || fail "an image was written"
  "${mpirun[@]}" 1 "$render" "${args[@]}" -o b/img.exr : -np 1 "$render" "${args[@]}" -o b/img.exr \
    --seed 8 > b.log 2>&1
  rc=$?
  [ "$rc" -ne 0 ] || fail "ranks with different seeds, yet mpirun exited 0"
  grep -q "different scenes or settings" b.log || { cat b.log; fail "no message for different settings"; }
  [ ! -e b/img.exr ] || fail "an image was written"
  echo "a rank that cannot start, or starts with other settings: every rank exits 1"
  ;;
control)
  # --nee residual-ratio: the grid's learned control travels with the pass
  # boundary (pnt_mpi_end_pass), so K ranks learn what one process learns
  # (majorants and floors exactly, controls up to the rounding of summed
  # densities): same evaluation counts within 1%, same image to that
  # rounding (reported, not required, when not bit for bit).
  args=("${common[@]}" --passes 5 --nee residual-ratio)
  "$render" "${args[@]}" -o one/img.exr --stats one/s.json || fail "residual-ratio, one process"
  evals() { grep -o '"evaluations": [0-9]*' "$1" | head -1 | grep -o '[0-9]*$'; }
  for k in 2 3; do
    "${mpirun[@]}" "$k" "$render" "${args[@]}" -o k$k/img.exr --stats k$k/s.json \
      || fail "residual-ratio, mpirun -np $k"
    a=$(evals one/s.json) b=$(evals k$k/s.json)
    [ -n "$a" ] && [ -n "$b" ] || fail "no evaluation counts"
    [ $(( (a > b ? a - b : b - a) * 100 )) -le "$a" ] || fail "K=$k: $b evaluations vs $a"
    if cmp -s one/img.exr k$k/img.exr; then echo "K=$k: image bit-identical to one process"
    else echo "K=$k: image differs from one process in rounding"; fi
  done
  ;;
*) fail "unknown mode $mode" ;;
esac
echo "render_mpi $mode: ok"

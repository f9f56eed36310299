#!/usr/bin/env bash
# interrupt_snapshots.sh GRANJUMP SCENE: nothing lost for the snapshots of `granjump simulate` (issue 8,
# item 5). One complete run gives the reference snapshot directory (the DEM is deterministic on one thread).
# Then runs are killed with SIGTERM and SIGKILL once snapshot K (0, 12, 36 of 40) is in place, a few ms later;
# each must leave:
#   - snapshot files that are complete, i.e. byte-identical to the reference's file of the same name;
#   - no snapshots.toml (the manifest is written last: its absence marks the directory incomplete), unless
#     every snapshot was in place, in which case the directory equals the reference: a kill that lands after
#     the manifest (the run is then only closing its other outputs) leaves a complete directory;
#   - nothing else but "<file>.tmp.<pid>" temporaries, which no reader takes for a snapshot;
# and `granjump measure --snapshots` must refuse an incomplete directory (exit 2, one line naming it).
set -u
gj=$1 scene=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
run() { exec "$gj" simulate --scene "$scene" --threads 1 --no-progress --snapshots "$1/snaps" --flux-csv "$1/flux.csv"; }
mkdir -p "$dir/reference"
start=$(date +%s.%N)
( run "$dir/reference" ) >/dev/null 2>"$dir/reference.err" || { echo "FAIL: reference run failed"; cat "$dir/reference.err"; exit 1; }
full=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
nref=$(ls "$dir/reference/snaps"/snap_*.csv | wc -l)
[[ -f $dir/reference/snaps/snapshots.toml && $nref -ge 10 ]] || { echo "FAIL: reference run wrote $nref snapshots"; exit 1; }
"$gj" measure --snapshots "$dir/reference/snaps" >/dev/null 2>&1 ||
  { echo "FAIL: measure refuses the complete reference directory"; exit 1; }
echo "reference run: $full s wall, $nref snapshots"
n=0 partial=0 none=0 complete=0 tmp=0
for sig in TERM KILL; do
  # kill once snapshot K is in place (K spread over the run's 40), after a delay of 0-15 ms that moves the
  # kill across the write of the next snapshot
  for k_ms in 0:0 12:10 36:3; do
    kk=${k_ms%:*} ms=${k_ms#*:}
    frac="snapshot $kk + $ms ms"
    out="$dir/$sig-$kk"
    mkdir -p "$out"
    run "$out" >/dev/null 2>&1 &
    pid=$!
    want_file=$(printf '%s/snaps/snap_%04d.csv' "$out" "$kk")
    while [[ ! -e $want_file ]] && kill -0 "$pid" 2>/dev/null; do sleep 0.01; done
    sleep "0.0$(printf '%02d' "$ms")"
    kill -s "$sig" "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    rc=$?
    n=$((n + 1))
    snaps="$out/snaps"
    k=0 manifest=0
    for f in "$snaps"/* ; do
      [[ -e $f ]] || continue
      b=$(basename "$f")
      case $b in
        snap_????.csv)
          cmp -s "$f" "$dir/reference/snaps/$b" || { echo "FAIL: SIG$sig at $frac left $b differing from the reference"; exit 1; }
          k=$((k + 1)) ;;
        snapshots.toml)
          manifest=1
          cmp -s "$f" "$dir/reference/snaps/$b" || { echo "FAIL: snapshots.toml differs from the reference"; exit 1; } ;;
        *.tmp.*) tmp=$((tmp + 1)) ;;
        contacts)  # each snapshot's contact side file, written (atomically) before its grain CSV
          for c in "$f"/*; do
            [[ -e $c ]] || continue
            cb=$(basename "$c")
            case $cb in
              snap_????.csv)
                cmp -s "$c" "$dir/reference/snaps/contacts/$cb" ||
                  { echo "FAIL: SIG$sig at $frac left contacts/$cb differing from the reference"; exit 1; } ;;
              *.tmp.*) tmp=$((tmp + 1)) ;;
              *) echo "FAIL: SIG$sig at $frac left an unexpected file $c"; exit 1 ;;
            esac
          done ;;
        *) echo "FAIL: SIG$sig at $frac left an unexpected file $f"; exit 1 ;;
      esac
    done
    for f in "$snaps"/snap_????.csv; do  # no grain snapshot without its contacts
      [[ -e $f ]] || continue
      [[ -e $snaps/contacts/$(basename "$f") ]] ||
        { echo "FAIL: SIG$sig at $frac left $(basename "$f") without its contact file"; exit 1; }
    done
    if [[ $rc == 0 || $manifest == 1 ]]; then
      [[ $k == "$nref" ]] ||
        { echo "FAIL: SIG$sig at $frac (exit $rc) left a snapshots.toml with $k of $nref snapshots"; exit 1; }
      [[ $manifest == 1 ]] || { echo "FAIL: a finished run left no snapshots.toml"; exit 1; }
      complete=$((complete + 1))
    elif [[ $k == 0 ]]; then
      none=$((none + 1))
    else
      partial=$((partial + 1))
      msg=$("$gj" measure --snapshots "$snaps" 2>&1 >/dev/null)
      mrc=$?
      [[ $mrc == 2 && $(printf '%s\n' "$msg" | wc -l) == 1 && $msg == *"no snapshots.toml"*"did not finish"* ]] ||
        { echo "FAIL: measure on the incomplete directory of SIG$sig at $frac: exit $mrc, '$msg'"; ls -la "$snaps"; exit 1; }
    fi
    echo "SIG$sig at $frac: exit $rc, $k of $nref snapshots left, all complete"
  done
done
[[ $partial -ge 1 ]] || { echo "FAIL: no kill landed in the snapshot phase ($none left none, $complete finished)"; exit 1; }
echo "ok: $n killed runs: $partial left complete snapshots without a manifest (refused by measure), $none left none, $complete finished; $tmp temporaries left (by SIGKILL/SIGTERM during a write)"

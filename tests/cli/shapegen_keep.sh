#!/usr/bin/env bash
# shapegen replaces its membrane file only when the cells change (issue #34, item 4): run twice
# into one directory with the same config, the membrane file and the outputs beside it keep their
# bytes and time stamps (the pipelines' runs downstream of rbc.h5 are then not out of date); a
# config key that is no part of the cells (minimizer.progress_every) keeps the membrane file,
# with the provenance (config) recorded inside it; a changed modulus rewrites it, and so does an
# existing file that is no membrane file. No temporary is left behind.
# Usage: shapegen_keep.sh <path to shapegen>
set -u
sg=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fails=0
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*"; }
out=$work/m
files=(rbc.h5 rbc.vtp rbc_energy.csv rbc_profile.csv)
# every output's bytes and modification time (ns), one line each
snapshot() { for f in "${files[@]}"; do echo "$f $(sha1sum < "$out/$f" | cut -c1-16) $(stat -c %.9Y "$out/$f")"; done; }
run() { "$sg" --set mesh.nodes=162 --set output.dir="$out" "$@"; }
no_temporaries() { ! ls "$out" | grep -q '\.tmp-' || fail "temporaries left: $(ls "$out" | grep '\.tmp-')"; }

run > "$work/1.log" 2>&1 || { echo "FAIL first shapegen: exit $?"; cat "$work/1.log"; exit 1; }
first=$(snapshot)
sleep 1.1  # a rewrite would show in the time stamps even on a file system of whole seconds

# the same config again: everything kept, said so in the log
run > "$work/2.log" 2>&1 || fail "second shapegen: exit $?"
[[ $(snapshot) == "$first" ]] && ok "the same config again: every output kept, bytes and time stamps" \
  || { fail "the same config rewrote outputs:"; diff <(echo "$first") <(snapshot); }
grep -q "rbc.h5: kept, with its time stamp: the same cells as this run's (membrane digest [0-9a-f]*" "$work/2.log" \
  && grep -q "unchanged, kept: .*rbc.h5, .*rbc.vtp, .*rbc_energy.csv, .*rbc_profile.csv" "$work/2.log" \
  && ok "the log says so: $(grep -o 'kept, with its time stamp.*moduli)' "$work/2.log")" \
  || { fail "no log line for the kept files:"; tail -n 4 "$work/2.log"; }
no_temporaries

# a key outside the cells: the membrane file kept, with the config of the run that made it
run --set minimizer.progress_every=7 > "$work/3.log" 2>&1 || fail "progress_every: exit $?"
h5_line() { echo "$first" | grep '^rbc.h5 '; }
[[ $(snapshot | grep '^rbc.h5 ') == "$(h5_line)" ]] && ok "minimizer.progress_every changed: rbc.h5 kept" \
  || fail "minimizer.progress_every changed: rbc.h5 rewritten"
/usr/bin/python3 - "$out/rbc.h5" <<'PY' && ok "its recorded config is still the first run's" || fail "the kept file's recorded config changed"
import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    cfg = f.attrs["config"]
    cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
sys.exit(0 if "progress_every = 500" in cfg else 1)
PY
no_temporaries

# a changed modulus: rewritten, with the reason
sleep 1.1
run --set membrane.K_V=60 > "$work/4.log" 2>&1 || fail "K_V: exit $?"
now=$(snapshot | grep '^rbc.h5 ')
[[ $(echo "$now" | cut -d' ' -f2) != $(h5_line | cut -d' ' -f2) && $(echo "$now" | cut -d' ' -f3) != $(h5_line | cut -d' ' -f3) ]] \
  && ok "membrane.K_V changed: rbc.h5 rewritten (new bytes, new time stamp)" || fail "membrane.K_V changed: rbc.h5 kept"
grep -q "rbc.h5: replaced: its cells differ (membrane digest [0-9a-f]*, now [0-9a-f]*)" "$work/4.log" \
  && ok "the log says why: $(grep -o 'replaced: .*' "$work/4.log")" || { fail "no reason in the log:"; tail -n 4 "$work/4.log"; }
grep -q "^wrote .*rbc.h5, .*rbc.vtp, .*rbc_energy.csv, .*rbc_profile.csv" "$work/4.log" || fail "not every output written anew"
no_temporaries

# an existing file that is no membrane file: replaced
echo "not hdf5" > "$out/rbc.h5"
run --set membrane.K_V=60 > "$work/5.log" 2>&1 || fail "over a broken file: exit $?"
grep -q "rbc.h5: replaced: it is not a readable membrane file" "$work/5.log" \
  && ok "a broken existing file is replaced" || { fail "a broken existing file:"; tail -n 4 "$work/5.log"; }
no_temporaries

[[ $fails -eq 0 ]] || { echo "$fails failure(s)"; exit 1; }
echo "all ok"

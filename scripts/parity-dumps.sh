#!/bin/sh
# Parity dumps: dump-step of every agent (debug preset, seed 3, one thread; synthetic batch, and the task
# batch for hrssm and dreamerv3) and `info` at paper size, into OUTROOT. Compare two binaries' folders
# with scripts/compare-dumps.py BEFORE/AGENT AFTER/AGENT and cmp on the info-*.json files.
# usage: scripts/parity-dumps.sh BIN OUTROOT (OUTROOT must exist)
BIN=$1; OUT=$2
for A in hrssm hrssm-nomask hrssm-nobisim hrssm-normpred hrssm-altsim dreamerv3 dreamerv3-nodecoder; do
  $BIN debug dump-step --agent $A --preset debug --seed 3 --threads 1 --synthetic --out $OUT/$A > $OUT/$A.log 2>&1 || echo "FAIL $A"
  $BIN info --agent $A --preset paper --task walker_walk > $OUT/info-$A.json 2>&1 || echo "FAIL info $A"
done
for A in hrssm dreamerv3; do
  $BIN debug dump-step --agent $A --preset debug --seed 3 --threads 1 --out $OUT/task-$A > $OUT/task-$A.log 2>&1 || echo "FAIL task $A"
done
echo DUMPS_DONE

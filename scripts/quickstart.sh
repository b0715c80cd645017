#!/usr/bin/env bash
# Installs dependencies, builds, and runs a short default training run of the tiny `debug` HRSSM agent
# on cartpole_balance, printing progress; then evaluates it. Running it again resumes the run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh --target hrssm
./build/hrssm train --agent hrssm --preset debug --task cartpole_balance --steps 1000 --logdir runs/quickstart "$@"
./build/hrssm eval --logdir runs/quickstart --episodes 2

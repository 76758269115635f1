#!/bin/sh
# Trains the six uncertainty networks of the RBF-backstepping controller (thesis 5.1.3.1-5.1.3.2;
# docs/rbf-backstepping-data.md, docs/rbf-backstepping.md) and installs them where the
# rbf_backstepping controller looks by default:
#   1. configs/rbf_backstepping_data.json         -> runs/rbf_backstepping_data/timeseries.csv
#   2. configs/rbf_backstepping_fit_h{x,...}.json  -> runs/rbf_backstepping_fit_h*/model.json
#   3. copies of the six model.json               -> configs/models/rbf_backstepping/h_*.json
# Run from anywhere; it works from the repository root (the fit configs read
# ../runs/rbf_backstepping_data/timeseries.csv relative to configs/, i.e. runs/ at the root).
# CICADA names the cicada binary (default build/bin/cicada under the repository root).
set -eu

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cicada=${CICADA:-build/bin/cicada}
if [ ! -x "$cicada" ]; then
  echo "train_rbf_backstepping.sh: no cicada binary at '$cicada' (build first, or set CICADA)" >&2
  exit 2
fi

"$cicada" run configs/rbf_backstepping_data.json --out runs/rbf_backstepping_data --quiet
mkdir -p configs/models/rbf_backstepping
for axis in x y z phi theta psi; do
  name=rbf_backstepping_fit_h$axis
  "$cicada" run "configs/$name.json" --out "runs/$name" --quiet
  cp "runs/$name/model.json" "configs/models/rbf_backstepping/h_$axis.json"
  echo "h_$axis: runs/$name/metrics.json -> configs/models/rbf_backstepping/h_$axis.json"
done

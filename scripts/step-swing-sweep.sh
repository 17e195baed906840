#!/bin/bash
# Step-count error on the Navigine and Oxford logs for one set of detector flags.
# usage: scripts/step-swing-sweep.sh [indoorfuse steps flags], e.g. --min-swing 2.5
# Data from $INDOORFUSE_DATA_DIR (default ../shared/data beside the checkout).
ROOT=$(cd "$(dirname "$0")/.." && pwd)
D=${INDOORFUSE_DATA_DIR:-$ROOT/../shared/data}; tot=0; out=""
for f in $D/navigine-pedometer-logs/*.log; do e=$("$ROOT"/build/bin/indoorfuse steps --input $f --format navigine --json "$@" | python3 -c "import json,sys; print(json.load(sys.stdin)['error_steps'])"); out="$out $e"; tot=$((tot + ${e#-}));  done
ox=""; otot=0
for f in $D/oxford-step-counter/validation/*.csv; do e=$("$ROOT"/build/bin/indoorfuse steps --input $f --format oxford --json "$@" | python3 -c "import json,sys; print(json.load(sys.stdin)['error_steps'])"); ox="$ox $e"; otot=$((otot + ${e#-})); done
echo "$* | navigine$out sum=$tot | oxford$ox sum=$otot"

#!/bin/sh
# Wall time of the hidden-effect tests (target: at most 15 min on the 2-core machine), measured here
# rather than by a timed test. Run with nothing else on the cores:
#
#   bench/hidden_effects_time.sh            # prints the pytest summary and the wall time
set -e
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
./tools/setup >/dev/null
. build/env.sh
start=$(date +%s)
rc=0
/usr/bin/python3 -m pytest -q -p no:cacheprovider tests/test_hidden_effects.py || rc=$?
end=$(date +%s)
echo "hidden-effect tests: $((end - start)) s wall ($(( (end - start) / 60 )) min $(( (end - start) % 60 )) s), $(nproc) cores"
exit $rc

#!/usr/bin/env bash
# Installs the build into a temporary prefix and uses it as a user would: a C++ project built with
# find_package(uafusion), the installed CLI finding its shipped model, and the installed Python
# package importing with it.   tests/consumer/run.sh BUILD_DIR [PYTHON]
set -euo pipefail
build=$(cd "$1" && pwd)
python=${2:-}
src=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$src/../.." && pwd)
# The README's C++ snippet, past its #includes, is word for word in main.cc.
python3 - "$repo/README.md" "$src/main.cc" <<'PY'
import re, sys
readme, main = open(sys.argv[1]).read(), open(sys.argv[2]).read()
block = re.search(r"## Use from C\+\+.*?```cpp\n(.*?)```", readme, re.S).group(1)
body = block.split('geometric_pose.h"\n', 1)[1]
sys.exit(0 if body in main else "the README's C++ snippet is not in tests/consumer/main.cc")
PY
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$src" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" -j2 > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer"
# The installed CLI, moved away from the source tree, finds share/uafusion/models by itself.
cd "$tmp"
if [ -e "$tmp/prefix/share/uafusion/models/uafusion_default.pt" ]; then
  "$tmp/prefix/bin/uafusion" pose "$repo/data/demo/images/pair00000_0.png" \
    "$repo/data/demo/images/pair00000_1.png" --K0 554.2562584,554.2562584,319.5,239.5 --json \
    | grep -q '"method": "fused"' && echo "installed CLI: fused pose with the installed model"
fi
if [ -n "$python" ]; then
  PYTHONPATH="$tmp/prefix/lib/python3/dist-packages" "$python" -c '
import uafusion
print("installed python module:", uafusion.__file__)
assert uafusion.__file__.startswith("'"$tmp"'")
if uafusion.with_network:
    print("installed model:", uafusion.Model.load().path)
'
fi
echo "consumer: ok"

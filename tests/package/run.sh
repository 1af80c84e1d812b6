#!/usr/bin/env bash
# Builds the Debian package from a build tree (cpack -G DEB) and checks what a user's apt would
# see: its metadata (name, version, the dependencies dpkg-shlibdeps found) and its contents (the
# CLI, the libraries and their CMake package, the headers, the Python module, the model).
#   tests/package/run.sh BUILD_DIR [python]   (python: the build has the Python module)
set -euo pipefail
build=$(cd "$1" && pwd)
python=${2:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && cpack -G DEB --config "$build/CPackConfig.cmake" > cpack.log 2>&1) \
  || { cat "$tmp/cpack.log"; exit 1; }
deb=$(ls "$tmp"/*.deb)
echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1))"
info=$(dpkg-deb --info "$deb")
contents=$(dpkg-deb --contents "$deb" | awk '{print $6}')
fail=0
need() {  # what: a grep pattern that must match
  if grep -qE "$2" <<< "$1"; then echo "has $3"; else echo "MISSING $3"; fail=1; fi
}
need "$info" '^ Package: uafusion$' "the package name"
need "$info" '^ Version: [0-9]+\.[0-9]+\.[0-9]+' "a version"
need "$info" '^ Depends:.*libopencv' "OpenCV in Depends"
need "$info" '^ Depends:.*libhdf5' "HDF5 in Depends"
need "$info" '^ Suggests:.*libceres-dev' "the -dev packages a C++ user needs in Suggests"
need "$contents" '^\./usr/bin/uafusion$' "the CLI"
need "$contents" '^\./usr/lib/.*libuafusion_pipeline\.a$' "the libraries"
need "$contents" '^\./usr/lib/.*cmake/uafusion/uafusionConfig\.cmake$' "the CMake package"
need "$contents" '^\./usr/include/uafusion/pipeline/geometric_pose\.h$' "the headers"
if [ -n "$python" ]; then
  need "$info" '^ Depends:.*python3-numpy' "python3-numpy in Depends"
  need "$contents" '^\./usr/lib/python3/dist-packages/uafusion/__init__\.py$' "the Python package"
  need "$contents" '^\./usr/lib/python3/dist-packages/uafusion/_uafusion.*\.so$' "the Python module"
fi
need "$contents" '^\./usr/share/uafusion/models/' "the shipped model"
exit $fail

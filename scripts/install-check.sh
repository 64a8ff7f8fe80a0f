#!/usr/bin/env bash
# The toolkit as others use it, from a built tree (default build/):
#   1. `cmake --install` into a temporary prefix; the installed programs run
#      from there and find OpenCV's image codecs from their own location
#      (their --version names the module; a calibration of the bundled
#      corridor images decodes them);
#   2. examples/ configured against that prefix out of the source tree
#      (find_package(activecal CONFIG)), built and run, and the first one
#      once more through pkg-config;
#   3. `import activecal` from the prefix's dist-packages;
#   4. `cpack -G DEB`: the package's control fields and file list, and
#      apt's dry run of installing it (its declared dependencies resolve).
# scripts/test.sh runs it after the plain suite.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
jobs="${ACTIVECAL_JOBS:-2}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

echo "== install into $prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
"$prefix/bin/activecal_calibrate" --version | tee "$work/version.txt"
grep -q "image codecs: $prefix/lib/activecal/libactivecal_image_codec.so" "$work/version.txt" ||
  { echo "install-check: the installed program does not load the installed codecs module" >&2; exit 1; }
"$prefix/bin/activecal_calibrate" --dataset="$root/datasets/corridor_images" --out="$work/corridor/result.yaml" \
  --jackknife=false --search=false >/dev/null
test -s "$work/corridor/result.yaml"

echo "== examples/ against the installed package"
cmake -S "$root/examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/examples" -j"$jobs" >/dev/null
for example in eye_in_hand_from_arrays custom_residual "monte_carlo --trials=4"; do
  echo "-- $example"
  # shellcheck disable=SC2086
  "$work/examples/"$example
done
echo "-- eye_in_hand_from_arrays through pkg-config"
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
# shellcheck disable=SC2046
g++ -std=c++17 -O1 "$root/examples/eye_in_hand_from_arrays.cc" -o "$work/from_pkg_config" \
  $(pkg-config --cflags --libs activecal)
"$work/from_pkg_config" >/dev/null

echo "== python3 -c 'import activecal' from the prefix"
python_dir=$(cd "$prefix" && ls -d lib/python3*/dist-packages | head -1)
PYTHONPATH="$prefix/$python_dir" /usr/bin/python3 -c \
  "import activecal, sys; print('activecal', activecal.__version__, 'from', activecal.__file__)" |
  tee "$work/python.txt"
grep -q "from $prefix/" "$work/python.txt"

echo "== cpack -G DEB"
(cd "$build" && cpack -G DEB -B "$work/deb" >/dev/null)
deb=$(ls "$work"/deb/*.deb)
dpkg-deb --field "$deb" Package Version Architecture Depends Recommends
dpkg-deb --contents "$deb" | awk '{print $6}' | grep -v '/$' | sed 's|^\./||' > "$work/files.txt"
echo "files: $(wc -l < "$work/files.txt") ($(du -h "$deb" | cut -f1) package)"
grep -E '^usr/local/(bin|lib/activecal|lib/cmake|lib/pkgconfig|lib/python3[^/]*/dist-packages/activecal)/' \
  "$work/files.txt" | sed 's/^/  /'
echo "  ... and $(grep -c '^usr/local/include/' "$work/files.txt") headers under include/activecal"
# Whether apt can satisfy the declared dependencies (as on a clean Debian 12).
if command -v apt-get >/dev/null 2>&1; then
  apt-get install --simulate --no-install-recommends "$deb" 2>/dev/null | grep -E '^(Inst|Conf) activecal' |
    sed 's/^/  apt: /' || { echo "install-check: apt cannot install $deb" >&2; exit 1; }
fi
echo "install-check: passed"

#!/usr/bin/env bash
# tests/install/install_test.sh BUILD_DIR SOURCE_DIR: Relief as an installed package, as a user
# outside the tree meets it (docs/extending.md):
#  1. `cmake --install` into a temporary prefix;
#  2. the two examples (examples/oren_nayar, examples/ripple) built against it with
#     find_package(Relief), and the BSDF once more with pkg-config alone;
#  3. the installed `relief` lists them with their parameters (RELIEF_PLUGIN_PATH), and renders
#     examples/scenes/ripples.json with both in every height mode of the ripple;
#  4. a program linked with Relief::relief renders a scene through the library.
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
work=$(mktemp -d -t relief-install-test.XXXXXX)
trap '[ -n "${KEEP:-}" ] || rm -rf "$work"' EXIT
prefix="$work/prefix"
fail() { echo "install_test: FAILED: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$work/install.log" || fail "cmake --install"
for f in bin/relief lib/librelief_core.a lib/librelief_materials.a lib/cmake/Relief/ReliefConfig.cmake \
         lib/pkgconfig/relief.pc include/relief/renderer/shading/plugin_sdk.h share/doc/relief/LICENSE; do
  [ -e "$prefix/$f" ] || fail "the install lacks $f"
done

for example in oren_nayar ripple; do
  cmake -S "$source/examples/$example" -B "$work/$example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$prefix" >"$work/$example.log" 2>&1 || { cat "$work/$example.log"; fail "configuring $example"; }
  cmake --build "$work/$example" >>"$work/$example.log" 2>&1 || { cat "$work/$example.log"; fail "building $example"; }
done
# pkg-config alone, as a Makefile would build it.
mkdir -p "$work/pc"
c++ $(PKG_CONFIG_PATH="$prefix/lib/pkgconfig" pkg-config --cflags relief) -O2 -shared -fPIC \
    -fvisibility=hidden "$source/examples/oren_nayar/oren_nayar.cpp" -o "$work/pc/liboren_nayar.so" \
  || fail "building the BSDF example with pkg-config --cflags relief"

relief="$prefix/bin/relief"
export RELIEF_PLUGIN_PATH="$work/oren_nayar:$work/ripple"
listing=$("$relief" plugins)
for expect in "oren_nayar (bsdf): Oren-Nayar rough diffuse reflection" "from: $work/oren_nayar/liboren_nayar.so" \
              "sigma : float = 20" "ripple (detail): Procedural ripples" "from: $work/ripple/libripple.so" \
              "technique : enum = \"bump\"  bump | parallax | pom | displacement"; do
  grep -qF -- "$expect" <<<"$listing" || { echo "$listing"; fail "relief plugins does not say: $expect"; }
done
markdown=$("$relief" plugins --markdown)
grep -qF 'From the plugin library `'"$work/ripple/libripple.so"'`' <<<"$markdown" \
  || fail "relief plugins --markdown does not name the ripple's library"
# The conformance checks every plugin gets.
checked=$("$relief" plugins --check 2>/dev/null) || { echo "$checked"; fail "relief plugins --check fails"; }
for expect in "oren_nayar       passed" "ripple           passed"; do
  grep -qF -- "$expect" <<<"$checked" || { echo "$checked"; fail "relief plugins --check does not say: $expect"; }
done
# The scene schema with the loaded plugins: the example scene validates against it.
"$relief" schema >"$work/relief-scene.schema.json"
/usr/bin/python3 - "$work/relief-scene.schema.json" "$source/examples/scenes/ripples.json" <<'PY' \
  || fail "examples/scenes/ripples.json does not validate against relief schema with its plugins"
import json, sys, jsonschema
schema, scene = (json.load(open(p)) for p in sys.argv[1:3])
jsonschema.Draft202012Validator(schema).validate(scene)
assert '"oren_nayar"' in json.dumps(schema) and '"ripple"' in json.dumps(schema)
PY
for mode in bump parallax pom displacement; do
  out="$work/ripples-$mode.exr"
  "$relief" render "$source/examples/scenes/ripples.json" --detail "$mode" --width 96 --height 64 \
      --spp 2 -o "$out" >"$work/render-$mode.log" 2>&1 || { cat "$work/render-$mode.log"; fail "rendering with --detail $mode"; }
  [ -s "$out" ] || fail "no image for --detail $mode"
done
# The pkg-config build loads and lists too (alone: its plugin has the CMake build's name).
pc_listing=$(RELIEF_PLUGIN_PATH="" "$relief" --plugins "$work/pc" plugins)
grep -qF "from: $work/pc/liboren_nayar.so" <<<"$pc_listing" \
  || fail "the pkg-config build of the BSDF does not load"
# Both libraries at once with one name: the second is refused, naming both.
if RELIEF_PLUGIN_PATH="$work/oren_nayar:$work/pc" "$relief" plugins >"$work/clash.log" 2>&1; then
  fail "two libraries with one plugin name were both accepted"
fi
grep -qF "has the name of a plugin of $work/oren_nayar/liboren_nayar.so" "$work/clash.log" \
  || { cat "$work/clash.log"; fail "the clash message does not name the first library"; }
unset RELIEF_PLUGIN_PATH

# The installed Python module.
py_mean=$(PYTHONPATH="$prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
  "import relief; print(float(relief.render('$source/scenes/demo.json', width=16, height=12, spp=2)['beauty'][:, :, 1].mean()))") \
  || fail "the installed Python module does not import and render"

cmake -S "$source/tests/install/embed" -B "$work/embed" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$prefix" >"$work/embed.log" 2>&1 || { cat "$work/embed.log"; fail "configuring the embedding program"; }
cmake --build "$work/embed" >>"$work/embed.log" 2>&1 || { cat "$work/embed.log"; fail "building the embedding program"; }
embedded=$("$work/embed/relief_embed" "$source/scenes/demo.json") || fail "the embedding program failed"
grep -qx "plugin diffuse" <<<"$embedded" || fail "the library's built-in plugins did not register"
mean=$(sed -n 's/^mean //p' <<<"$embedded")
awk -v m="$mean" 'BEGIN { exit !(m > 0.01 && m < 100) }' || fail "the embedded render's mean is $mean"
awk -v a="$mean" -v b="$py_mean" 'BEGIN { d = a - b; exit !(d < 1e-6 && d > -1e-6) }' \
  || fail "the library's render (mean $mean) and the Python module's ($py_mean) differ"
echo "install_test: passed (prefix $prefix; embedded render mean $mean, Python's $py_mean)"

#!/bin/sh
# The installed tree as a lab gets it: installs the build into a scratch prefix, moves the
# prefix elsewhere, then runs every installed tool - its --version and one real command -
# with a clean environment (env -i: no LD_LIBRARY_PATH, no PATH). Also checks that each
# tool and libotforce_drivers carry a relative RUNPATH, that each tool has its man page,
# and that the documents are installed.
# usage: relocated.sh BUILD_DIR SOURCE_DIR WORK_DIR VERSION
set -eu
build_dir=$1 source_dir=$2 work=$3 version=$4
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
mv "$work/prefix" "$work/moved"
root="$work/moved"
fail() { echo "relocated.sh: $*" >&2; exit 1; }

runpath() { readelf -d "$1" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p'; }
drivers=$(find "$root" -name 'libotforce_drivers.so.*.*.*' | head -n 1)
[ -n "$drivers" ] || fail "libotforce_drivers was not installed"
[ "$(runpath "$drivers")" = '$ORIGIN' ] || fail "$drivers has RUNPATH '$(runpath "$drivers")', not \$ORIGIN"
for doc in LICENSE README.md CHANGELOG.md physics.md; do
  [ -s "$root/share/doc/otforce/$doc" ] || fail "share/doc/otforce/$doc was not installed"
done

# One real command per tool, from the moved tree's own directory; the output must match.
scratch="$work/scratch"
mkdir -p "$scratch"
real_command() {
  tool=$1
  case $tool in
    # psd of an .npz with a plot: the readers' and the plot module from lib/otforce
    otf-calibrate) set -- psd "$source_dir/tests/data/real/pylake_reference_trace.npz:arr_0" \
                     --sample-rate-hz 78125 --radius-um 2.2 --temperature-c 20 --units V \
                     --fit-min-hz 100 --fit-max-hz 23000 --plot "$scratch/psd.png" --json
                   expect='"stiffness_pN_per_um": 1[67][0-9]\.' ;;
    otf-learn) set -- "$source_dir/tests/data/trials.csv" --json; expect='"r2": 0\.9' ;;
    otf-sim) set -- experiment2 --trials 1 --json; expect='"success_rate":\{"mean"' ;;
    otf-stage) set -- sim: move 10 20 30 --json; expect='"sent_z_um":30' ;;
    otf-haptic) set -- sim: info --json; expect='"max_force_N":[0-9]' ;;
    otf-detector) set -- "sim:?noise_V=0" read --seconds 0.05 --json; expect='"samples":[1-9]' ;;
    otf-vision) set -- render "$source_dir/tests/tools/data/scene.json" -o "$scratch/frame.png"
                expect='' ;;
    otf-teleop) set -- --duration-s 2 --no-realtime --json; expect='"ticks": [1-9]' ;;
    otf-emu) set -- jena-nv40 --link "$scratch/emu" --lifetime-s 1; expect='' ;;
    *) fail "$tool is installed, but this test has no real command for it: add one" ;;
  esac
  if ! env -i "$root/bin/$tool" "$@" > "$scratch/$tool.out" 2> "$scratch/$tool.err"; then
    cat "$scratch/$tool.err" >&2
    fail "env -i $tool $* failed"
  fi
  if [ -n "$expect" ] && ! grep -Eq "$expect" "$scratch/$tool.out"; then
    head -c 2000 "$scratch/$tool.out" >&2
    fail "$tool $*: no match for $expect"
  fi
}

count=0
for path in "$root"/bin/*; do
  tool=$(basename "$path")
  case $(runpath "$path") in
    '$ORIGIN/../lib'*) ;;
    *) fail "$tool has RUNPATH '$(runpath "$path")', not \$ORIGIN/../lib" ;;
  esac
  out=$(env -i "$path" --version) || fail "env -i $tool --version failed"
  [ "$out" = "$tool (otforce) $version" ] || fail "$tool --version printed '$out'"
  page="$root/share/man/man1/$tool.1"
  grep -q "^\.SH NAME" "$page" 2>/dev/null || fail "$tool has no man page at share/man/man1/$tool.1"
  grep -q "^$tool \\\\- manual page for" "$page" && fail "$tool.1 has help2man's stand-in NAME"
  real_command "$tool"
  count=$((count + 1))
done
# The vision frame written above is read back by the installed detector.
env -i "$root/bin/otf-vision" detect "$scratch/frame.png" --json | grep -q '"spheres":\[{' ||
  fail "otf-vision detect found no sphere in the frame it rendered"
[ "$count" -ge 8 ] || fail "only $count tools were installed"
echo "$count installed tools ran from the moved prefix $root with env -i"

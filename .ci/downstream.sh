#!/usr/bin/env bash
# eostab as another project sees it: install into a temporary prefix, check
# what was installed, then build examples/downstream/ (a C++ program on
# eostab::analysis, a C99 program on eostab::ctrl) three ways and check what the
# programs print against values computed independently:
#   1. find_package(eostab) with only CMAKE_PREFIX_PATH = a moved copy of the
#      prefix, from a copy of the example outside the source tree;
#   2. pkg-config (eostab.pc, eostab-ctrl.pc), the C program linked by cc;
#   3. FetchContent(SOURCE_DIR) of this source tree, asserting no side effects.
# Exits non-zero on the first failure. Installs what it needs (idempotent).
#
#   bash .ci/downstream.sh
#   EOSTAB_BUILD_DIR=/tmp/b bash .ci/downstream.sh     # install from (and build) that build folder
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_BUILD_DIR:-$root/build}"
jobs="${EOSTAB_JOBS:-2}"
python=/usr/bin/python3

need=()
for pkg in g++ cmake make pkg-config git python3 libtomlplusplus-dev libcli11-dev nlohmann-json3-dev; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "downstream.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

tmp="$(mktemp -d "${TMPDIR:-/tmp}/eostab-downstream-XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
t_start=$SECONDS
step() { echo "-- [$((SECONDS - t_start)) s] $*"; }
fail() {
  echo "downstream.sh: FAILED: $*" >&2
  exit 1
}

# ---- 0. The build to install (the same configuration scripts/test.sh uses) ---
step "build $build (every library, eostab_ctrl, eostab_cli)"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs" --target eostab_ctrl eostab_cli >/dev/null

# ---- 1. Install, and check the manifest ---------------------------------------
prefix="$tmp/prefix"
step "cmake --install $build --prefix $prefix"
cmake --install "$build" --prefix "$prefix" >/dev/null
manifest="$build/install_manifest.txt"
[[ -f "$manifest" ]] || fail "no $manifest"
mapfile -t installed < <(sed "s|^$prefix/||" "$manifest" | sort)
required=(
  bin/eostab
  include/eostab/eostab_ctrl.h include/eostab/version.hpp include/eostab/core/controller.hpp
  include/eostab/analysis/metrics.hpp include/eostab/sim/scenario.hpp
  lib/libeostab_ctrl.a
  lib/cmake/eostab/eostab-config.cmake lib/cmake/eostab/eostab-config-version.cmake
  lib/cmake/eostab/eostab-core-targets.cmake lib/cmake/eostab/eostab-sim-targets.cmake
  lib/cmake/eostab/eostab-targets.cmake
  lib/pkgconfig/eostab.pc lib/pkgconfig/eostab-ctrl.pc
  share/doc/eostab/README.md share/doc/eostab/LICENSE share/doc/eostab/CITATION.cff share/doc/eostab/CHANGELOG.md
  share/doc/eostab/docs/library.md share/doc/eostab/examples/downstream/CMakeLists.txt
)
# One static library per folder of src/ (but the C API's and the page server's).
while IFS= read -r d; do required+=("lib/libeostab_$d.a"); done < <(cd "$root/src" && for d in */; do
  d=${d%/}; [[ $d == c_api || $d == serve ]] || echo "$d"; done)
# Every scenario, header and document of the source tree is installed.
while IFS= read -r f; do required+=("share/eostab/$f"); done < <(cd "$root" && ls scenarios/*.toml)
while IFS= read -r f; do required+=("$f"); done < <(cd "$root" && find include -name '*.hpp' -o -name '*.h' | sort)
while IFS= read -r f; do required+=("share/doc/eostab/$f"); done < <(cd "$root" && ls docs/*.md)
missing=0
declare -A is_installed=()
for f in "${installed[@]}"; do is_installed["$f"]=1; done
for f in "${required[@]}"; do
  if [[ -z "${is_installed[$f]:-}" ]]; then
    echo "  not installed: $f" >&2
    missing=1
  fi
done
((missing == 0)) || fail "the install manifest lacks what is listed above"
for f in "${installed[@]}"; do
  case "$f" in
    *eostab_tests* | *bench_* | *fuzz_* | *eostab-data-dir.txt) fail "installed a build-tree/test file: $f" ;;
  esac
done
# The installed tree names no path of the source or build tree.
if grep -rlaF -e "$root" -e "$build" "$prefix" >/dev/null; then
  grep -rlaF -e "$root" -e "$build" "$prefix" >&2
  fail "installed files name the source or build folder"
fi
echo "   manifest: ${#installed[@]} files, all ${#required[@]} required present:"
printf '%s\n' "${installed[@]}" | awk -F/ '{
    k = $1 "/" $2; if ($1 == "share" || $1 == "include" && NF > 3) k = k "/" $3
    n[k]++ } END { for (k in n) printf "     %3d  %s\n", n[k], k }' | sort -k2

# ---- 2. The installed program, moved ----------------------------------------------
# A copy of the whole prefix elsewhere: the program must find its scenarios
# relative to itself, the CMake package and the .pc files must follow it.
moved="$tmp/moved-prefix"
cp -a "$prefix" "$moved"
rm -rf "$prefix"
work="$tmp/work"
mkdir -p "$work"
cd "$work"
step "installed program at $moved/bin/eostab"
version="$("$moved/bin/eostab" --version)"
echo "   $version"
head_commit="$(git -C "$root" rev-parse HEAD 2>/dev/null || echo unknown)"
[[ "$version" =~ ^eostab\ [0-9]+\.[0-9]+\.[0-9]+\ \(git\ ([0-9a-f]{8}|unknown)(,\ dirty)?\)$ ]] ||
  fail "--version: unexpected format: $version"
if [[ "$head_commit" != unknown ]] && [[ "$(git -C "$root" rev-parse --show-toplevel)" == "$root" ]]; then
  [[ "${BASH_REMATCH[1]}" == "${head_commit:0:8}" ]] || fail "--version names ${BASH_REMATCH[1]}, HEAD is ${head_commit:0:8}"
fi
default_dir="$("$moved/bin/eostab" paper --help | sed -n 's/.*--scenarios DIR=\([^ ]*\).*/\1/p')"
[[ "$default_dir" == "$moved/share/eostab/scenarios" ]] ||
  fail "paper --help: default scenarios $default_dir, expected $moved/share/eostab/scenarios"
echo "   paper --help: --scenarios DIR=$default_dir"
"$moved/bin/eostab" paper --out "$work/paper" --jobs "$jobs" | tail -n 1 | sed 's/^/   /'
[[ -f "$work/paper/report.md" ]] || fail "installed eostab paper wrote no report.md"

# ---- 3. find_package(eostab) from a copy of the example -----------------------------
cp -r "$root/examples/downstream" "$tmp/downstream-src"
ds="$tmp/build-package"
step "examples/downstream against $moved via find_package (CMAKE_PREFIX_PATH only)"
cmake -S "$tmp/downstream-src" -B "$ds" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$moved" \
  -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "${launcher[@]}" >/dev/null
cmake --build "$ds" -j "$jobs" >/dev/null
if grep -rlaF -e "$root" -e "$build" "$ds" >/dev/null; then
  grep -rlaF -e "$root" -e "$build" "$ds" >&2
  fail "the downstream build refers to the source or build tree"
fi
grep -q "^eostab_DIR:PATH=$moved/lib/cmake/eostab$" "$ds/CMakeCache.txt" || fail "eostab_DIR is not the moved prefix"
# A program that only simulates needs neither Ceres nor NLopt: the package's
# "sim" component looks for neither, and neither is on the link line.
if grep -qiE "ceres|nlopt" "$ds/CMakeCache.txt" "$ds/CMakeFiles/eostab_downstream_metrics.dir/link.txt"; then
  grep -iE "ceres|nlopt" "$ds/CMakeFiles/eostab_downstream_metrics.dir/link.txt" >&2 || true
  fail "the simulator-only program found or links Ceres or NLopt"
fi
if nm -C "$ds/eostab_downstream_metrics" | grep -qE "ceres::|nlopt_"; then fail "Ceres or NLopt code in the simulator-only program"; fi
echo "   eostab::analysis alone: no Ceres, no NLopt on the link line or in the program"

scenario="$moved/share/eostab/scenarios/step-disturbed.toml"
"$ds/eostab_downstream_metrics" "$scenario" >"$tmp/metrics-package.txt"
"$ds/eostab_downstream_ctrl" >"$tmp/ctrl-package.txt"
sed 's/^/   /' "$tmp/metrics-package.txt"
sed -n '1,3p;$p' "$tmp/ctrl-package.txt" | sed 's/^/   /'

# The references: the installed program on the same scenario (metrics as JSON),
# and on the step test with the C program's 1 ms control period (its trace).
"$moved/bin/eostab" compare "$scenario" --format json >"$tmp/compare.json"
"$moved/bin/eostab" run "$moved/share/eostab/scenarios/step.toml" --set simulation.control_period_s=1e-3 \
  --out "$tmp/step-1ms" >"$tmp/step-1ms.txt"

step "check the programs' output"
"$python" - "$tmp/metrics-package.txt" "$tmp/compare.json" "$tmp/ctrl-package.txt" \
  "$tmp/step-1ms/i-nftsmc.csv" "$tmp/step-1ms.txt" "$version" <<'EOF'
import csv, json, math, re, sys

metrics_txt, compare_json, ctrl_txt, trace_csv, run_txt, version = sys.argv[1:7]
fails = []

# C++ program: the library's metrics equal the installed program's, exactly,
# and the settling times are the ones docs/reproduction.md reports.
lines = open(metrics_txt).read().splitlines()
if not lines[0].startswith("# " + version + ","):
    fails.append(f"library version line {lines[0]!r} is not the program's {version!r}")
ours = {}
for line in lines[1:]:
    name, *kv = line.split()
    ours[name] = {k: (None if v == "none" else float(v)) for k, v in (x.split("=") for x in kv)}
ref = json.load(open(compare_json))["controllers"]
if sorted(ours) != sorted(ref):
    fails.append(f"controllers {sorted(ours)} != {sorted(ref)}")
for name, m in ours.items():
    for key in ("settling_time_s", "rise_time_s", "overshoot_pct", "iae_rad_s"):
        if m[key] != ref[name][key]:
            fails.append(f"{name} {key}: library {m[key]!r}, eostab compare {ref[name][key]!r}")
for name, want in (("i-nftsmc", 2.097), ("smc", 3.723)):
    if abs(ours[name]["settling_time_s"] - want) > 5e-4:
        fails.append(f"{name} settling {ours[name]['settling_time_s']} s, docs/reproduction.md says {want} s")

# C program: tick 0 is the hand-computed first command; ticks 0-9 equal the
# simulator's trace (RK4, double) within float rounding; settling time equal.
ticks = []
for line in open(ctrl_txt):
    m = re.match(r"tick (\d+) t_s=(\S+) theta_rad=(\S+) omega_rad_s=(\S+) u_V=(\S+)", line)
    if m:
        ticks.append([float(x) for x in m.groups()])
summary = open(ctrl_txt).read().splitlines()[-1]
b = 11.0 * 6.0 / (0.6 * 7.77)          # Ku Km / (J R)
u0 = 1.5 / b                           # e = -1, e-dot = 0, D-hat = 0: U = epsilon / b
if len(ticks) != 10 or abs(ticks[0][4] - u0) > 1e-6 * u0:
    fails.append(f"first command {ticks[0][4] if ticks else None}, hand-computed epsilon/b = {u0:.9g}")
rows = [r for r in csv.DictReader(l for l in open(trace_csv) if not l.startswith("#"))]
for k, t, theta, omega, u in ticks:
    row = rows[int(k)]
    if abs(float(row["t_s"]) - t) > 1e-9:
        fails.append(f"tick {int(k)}: trace row time {row['t_s']} != {t}")
    for what, mine, sim, scale in (("u_V", u, float(row["u_V"]), 0.1), ("theta_rad", theta, float(row["theta_rad"]), 1e-4)):
        if abs(mine - sim) > 1e-5 * max(abs(sim), scale):
            fails.append(f"tick {int(k)} {what}: C API {mine!r}, simulator {sim!r}")
sim_settling = re.search(r"i-nftsmc: settling (\S+) s", open(run_txt).read()).group(1)
c_settling = re.search(r"settling_time_s=(\S+)", summary).group(1)
if sim_settling != c_settling:
    fails.append(f"C loop settles at {c_settling} s, the simulator at {sim_settling} s")

if fails:
    print("\n".join("   MISMATCH " + f for f in fails))
    sys.exit(1)
print(f"   C++: {len(ours)} controllers, metrics equal to `eostab compare --format json` "
      f"(i-nftsmc settling {ours['i-nftsmc']['settling_time_s']:.3f} s, smc {ours['smc']['settling_time_s']:.3f} s)")
print(f"   C:   first command {ticks[0][4]:.8g} V = epsilon/b; 10 ticks within 1e-5 of the simulator; "
      f"settling {c_settling} s in both")
EOF

# ---- 4. pkg-config ------------------------------------------------------------------
step "examples/downstream through pkg-config"
export PKG_CONFIG_PATH="$moved/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
[[ "$(pkg-config --modversion eostab)" == "$(pkg-config --modversion eostab-ctrl)" ]] || fail "pc versions differ"
pc="$tmp/build-pkgconfig"
mkdir -p "$pc"
# shellcheck disable=SC2046
c++ -std=c++20 -O2 "$tmp/downstream-src/metrics.cpp" -o "$pc/metrics" $(pkg-config --cflags --libs eostab)
# The C API with the C compiler alone: no C++ runtime needed.
# shellcheck disable=SC2046
cc -std=c99 -pedantic -Wall -Wextra -Werror -O2 "$tmp/downstream-src/step_ctrl.c" -o "$pc/ctrl" \
  $(pkg-config --cflags --libs eostab-ctrl)
"$pc/metrics" "$scenario" >"$tmp/metrics-pc.txt"
"$pc/ctrl" >"$tmp/ctrl-pc.txt"
cmp "$tmp/metrics-pc.txt" "$tmp/metrics-package.txt" || fail "pkg-config C++ program printed something else"
cmp "$tmp/ctrl-pc.txt" "$tmp/ctrl-package.txt" || fail "pkg-config C program printed something else"
echo "   pkg-config $(pkg-config --modversion eostab): both programs print the same as the CMake build"

# ---- 5. As a subproject ---------------------------------------------------------------
# No CMAKE_BUILD_TYPE: check-subproject.cmake asserts eostab left it empty.
# -O0 and a unity build through the parent's settings (CMAKE_UNITY_BUILD, as a
# parent project may set it for all its targets): the quickest build of the
# libraries the programs link, and their programs must still print what the
# installed -O3 build prints, to the last digit.
sub="$tmp/build-subproject"
step "examples/downstream with eostab as a subproject (FetchContent SOURCE_DIR=$root)"
cmake -S "$tmp/downstream-src" -B "$sub" -DEOSTAB_DOWNSTREAM_SOURCE="$root" -DEOSTAB_DOWNSTREAM_CHECK_SUBPROJECT=ON \
  -DEOSTAB_DOWNSTREAM_EXPECT_BUILD_TYPE= -DCMAKE_CXX_FLAGS=-O0 -DCMAKE_C_FLAGS=-O0 -DCMAKE_UNITY_BUILD=ON "${launcher[@]}" \
  >"$tmp/subproject-configure.log" 2>&1 || { cat "$tmp/subproject-configure.log" >&2; fail "subproject configure"; }
grep "eostab subproject" "$tmp/subproject-configure.log" | sed 's/^-- /   /'
cmake --build "$sub" -j "$jobs" >/dev/null
"$sub/eostab_downstream_metrics" "$scenario" >"$tmp/metrics-sub.txt"
"$sub/eostab_downstream_ctrl" >"$tmp/ctrl-sub.txt"
cmp "$tmp/metrics-sub.txt" "$tmp/metrics-package.txt" || fail "subproject C++ program printed something else"
grep -qiE "libceres|libnlopt|-lnlopt|-lceres" "$sub/CMakeFiles/eostab_downstream_metrics.dir/link.txt" &&
  fail "as a subproject, the simulator-only program links Ceres or NLopt"
cmp "$tmp/ctrl-sub.txt" "$tmp/ctrl-package.txt" || fail "subproject C program printed something else"
# What the parent's build compiled of eostab: the libraries its programs link, nothing above them.
mapfile -t built < <(cd "$sub" && find . -name 'libeostab_*.a' -printf '%f\n' | sort)
for lib in "${built[@]}"; do
  case "$lib" in
    libeostab_ident.a | libeostab_tune.a | libeostab_pareto.a | libeostab_paper.a | libeostab_freq.a)
      fail "as a subproject, the parent's build compiled $lib, which neither program links" ;;
  esac
done
echo "   subproject: built ${built[*]} only"
echo "   subproject: both programs print the same as the installed build"

step "downstream: all checks passed"

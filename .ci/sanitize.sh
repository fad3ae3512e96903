#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer, in
# its own build directory (-DEOSTAB_SANITIZE=ON), with floating-point
# exceptions (FE_INVALID, FE_DIVBYZERO) trapped in the simulation tests, in fact
# in every test but the four about the non-finite path (tests/test_fpe.cpp:
# EOSTAB_TRAP_FPE names the tests, gtest filter syntax).
# Installs what it needs (idempotent).
#
#   bash .ci/sanitize.sh
#   EOSTAB_ASAN_BUILD=/tmp/ba EOSTAB_TRAP_FPE="Simulator.*:Fpe*" bash .ci/sanitize.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_ASAN_BUILD:-$root/build-asan}"
jobs="${EOSTAB_JOBS:-2}"

need=()
for pkg in g++ cmake make libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libgtest-dev gnuplot-nox libceres-dev libnlopt-cxx-dev pkg-config libcpp-httplib-dev; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "sanitize.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
# -O1 -g1, as the sanitizers' documentation recommends for speed of the
# instrumented code with usable reports (line tables): half the compile time of
# RelWithDebInfo's -O2 -g. The test files and the program's subcommand files,
# which only drive the library, at -O0 (EOSTAB_SANITIZE_DRIVER_OPT), and both
# as unity builds: together what makes this stage fit the CI budget.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEOSTAB_SANITIZE=ON -DEOSTAB_BUILD_TESTS=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DEOSTAB_BUILD_BENCH=OFF -DEOSTAB_FUZZ=OFF -DEOSTAB_PYTHON=OFF -DEOSTAB_UNITY_BUILD=ON -DEOSTAB_UNITY_BUILD_LIBRARY=ON -DEOSTAB_SANITIZE_DRIVER_OPT=-O0 "${launcher[@]}" > /dev/null
cmake --build "$build" -j "$jobs"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Every test traps, except those whose subject is the non-finite path
# itself: they show that std::pow(-8, 1/3) is NaN, or drive the laws with
# errors so large that intermediate terms overflow, and check that step()
# drops the result (never NaN out of step()). For them FE_INVALID is the
# expected path, not a fault. A new test of that kind goes on this list, with
# its reason. (Validation is not on it: core::check() and the C API compare a
# NaN parameter only quietly, so CApi.EachInvalidParameterIsNamedByItsField
# runs with the traps on.)
nonfinite_tests="SignCorrectPowers.NegativeInputsKeepTheSign"
nonfinite_tests+=":FloatCore.NeverNaNForFiniteInputs:Controller.NeverEmitsNaNForHugeErrors"
# Issue 8: a NaN reference, an infinite surface, NaN samples in a trace, on purpose.
nonfinite_tests+=":NonFinite.*"
# The no-allocation tests of the float core and the C API: every 101st input
# has theta = 1e30, which overflows the single-precision surface to inf on
# purpose (the never-NaN path must not allocate either).
nonfinite_tests+=":NoAlloc.FloatCoreStepAllocatesNothing:NoAlloc.CApiInitAndStepAllocateNothing"
export EOSTAB_TRAP_FPE="${EOSTAB_TRAP_FPE-*-$nonfinite_tests}"
echo "sanitize.sh: ASan+UBSan, FP traps in: ${EOSTAB_TRAP_FPE:-<none>}"
# Fifteen tests are left to the Release stage, where they run as they are:
# - the 100-trial statistics of the identification: 95 of 100 within two
#   standard errors, and the coverage of the white and the Newey-West errors
#   with white noise, coloured noise and a drift (IdentifyErrors.*), 6-10 s
#   each in Release and 4-6 minutes each instrumented. They run the code the
#   other Identify.*, CliIdentify.* and NeweyWest.* tests run here, 100 times
#   over; their subject is a statistic, not memory or undefined behaviour;
# - the two closed-form margin checks of the linear loop (the eigenvalues'
#   bisection to 1e-6), 0.2-0.9 s in Release and 150 s each instrumented:
#   their code is the one FreqLinear.MeasuredResponsesMatchTheExactDiscreteLoop
#   and the other FreqLinear.* tests run here;
# - two identifications of the delay profile and of a saturated command, 5 and
#   2 s in Release, 195 and 56 s instrumented (the Jets of the output-error fit
#   through every delay of the profile, several fits each): their code is the
#   one DelayProfile.ALogWithoutDelayProfilesToZeroAndSaysSo, the other
#   Identify.* tests and the CLI's --saturation-V cases run here;
# - `eostab paper --pareto` end to end (PaperReproduction.ParetoSectionRunsParetosDefaults,
#   3 scenarios x 5 laws x 14 bounds, 13 s of CPU in Release): the paper runs
#   instrumented in PaperReproduction.WritesEveryOutput and the fronts' engine
#   in Pareto.*; this one checks which defaults the section passes;
# - the limit cycle's amplitude against the closed-form delay
#   (Margins.LimitCycleAmplitudeAroundTheClosedFormDelay), 0.3 s in Release and
#   111 s instrumented (the cold CI run of 5f78b68): its sweep of added delays
#   runs instrumented in CliFreq's --amplitude-delays-s case, and its bisection
#   in the other Margins.* tests;
# - five whose subject is the files around the code, not the code (the cold CI
#   run of 14899f6, instrumented): every log command of the README and docs/
#   as written (DocsCommands.*, 44 s: the commands' code runs in CliIdentify.*,
#   ExampleLogs.* and the CLI tests here); the bench log in five export forms
#   giving the same fit (ExampleLogs.EveryForm..., 34 s: the readers' dialects
#   and unit conversions run in LogReader.* and the other ExampleLogs.* here,
#   and fuzz_trace fuzzes the reader); the race of two sweeps resuming one folder
#   (Hardening2Lock.TwoSweeps..., 25 s: a 2000-run sweep kept running on
#   purpose; the lock's code runs in the other Hardening2Lock.* tests here);
#   the two copied-prefix DataDir tests (10 s each, copying the instrumented
#   program: the data-folder lookup runs in the other DataDir.* tests here).
release_only='^(Identify\.RecoversThePlantWithinTwoStandardErrorsIn95Of100Trials'
release_only+='|IdentifyErrors\.WhiteNoiseBothStandardErrorsAreHonest'
release_only+='|IdentifyErrors\.ColouredNoiseTheWhiteStandardErrorsAreOptimisticNeweyWestsAreNot'
release_only+='|IdentifyErrors\.ModelErrorDriftNeweyWestIsNearlyHonestTheWhiteErrorsAreNot'
release_only+='|FreqLinear\.ClosedFormMarginsAreConsistent|FreqLinear\.BisectedMarginsMatchTheClosedForm'
release_only+='|DelayProfile\.NeverEndsWorseThanTheDelayFreeFitWhereTheLocalSearchDoes'
release_only+='|Saturation\.GivenOrFoundTheSaturatedSamplesAreMaskedAndBIsRight'
release_only+='|PaperReproduction\.ParetoSectionRunsParetosDefaults'
release_only+='|Margins\.LimitCycleAmplitudeAroundTheClosedFormDelay'
release_only+='|DocsCommands\.EveryLogCommandOfTheReadmeAndTheDocsRunsAsWritten'
release_only+='|ExampleLogs\.EveryFormOfTheBenchLogIdentifiesTheSameAxis'
release_only+='|Hardening2Lock\.TwoSweepsResumingOneFolderDoNotBothWrite'
release_only+='|DataDir\.NoScenariosFoundIsALocatedErrorAndNothingIsWritten|DataDir\.ACopiedPrefixUsesItsOwnScenarios)$'
echo "sanitize.sh: left to the Release stage: $release_only"
ctest --test-dir "$build" --output-on-failure --no-tests=error -j "$jobs" -E "$release_only"

# CTest: cmake/eostab-build-info.cmake names the right commit, or "unknown".
#   cmake -DSCRIPT=cmake/eostab-build-info.cmake -DGIT=/usr/bin/git -DWORK=DIR -P check_build_info.cmake
# Cases: a folder without git (a source tarball), a folder inside another
# project's repository (vendored sources), the top of a checkout (clean, then
# dirty), an explicit EOSTAB_GIT_COMMIT, and "rewritten only when changed".
cmake_minimum_required(VERSION 3.21)

function(generate out source)
  execute_process(COMMAND "${CMAKE_COMMAND}" "-DEOSTAB_SOURCE=${source}" "-DEOSTAB_OUTPUT=${out}"
                          -DEOSTAB_VERSION=9.8.7 "-DEOSTAB_GIT=${GIT}" ${ARGN} -P "${SCRIPT}"
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "eostab-build-info.cmake failed for ${source}")
  endif()
endfunction()

function(expect out commit dirty)
  file(READ "${out}" text)
  foreach(want "return \"9.8.7\";" "git_commit() noexcept { return \"${commit}\"; }"
               "git_dirty() noexcept { return ${dirty}; }")
    string(FIND "${text}" "${want}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "${out}: expected `${want}` in:\n${text}")
    endif()
  endforeach()
  message(STATUS "ok: ${out}: ${commit}, dirty ${dirty}")
endfunction()

function(git_in dir)
  execute_process(COMMAND "${GIT}" -C "${dir}" -c user.name=t -c user.email=t@example.invalid ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "git ${ARGN} in ${dir}: ${err}")
  endif()
  set(git_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/tarball")

# 1. A tarball: no .git anywhere up the tree (WORK is inside the build folder,
#    which may itself be inside a checkout: GIT= disables git for this case,
#    and case 2 covers "inside another repository").
generate("${WORK}/tarball.cpp" "${WORK}/tarball" -DEOSTAB_GIT=)
expect("${WORK}/tarball.cpp" unknown false)
if(GIT)  # with git: not the top of a checkout either way
  generate("${WORK}/tarball-git.cpp" "${WORK}/tarball")
  expect("${WORK}/tarball-git.cpp" unknown false)
endif()

# 2.-4. Needs git.
if(GIT)
  set(repo "${WORK}/repo")
  file(MAKE_DIRECTORY "${repo}/vendor/eostab")
  file(WRITE "${repo}/vendor/eostab/a.txt" "a\n")
  git_in("${repo}" init -q)
  git_in("${repo}" add -A)
  git_in("${repo}" commit -q -m one)
  git_in("${repo}" rev-parse HEAD)
  set(head "${git_out}")

  generate("${WORK}/vendored.cpp" "${repo}/vendor/eostab")
  expect("${WORK}/vendored.cpp" unknown false)  # the parent's commit is not eostab's

  generate("${WORK}/clean.cpp" "${repo}")
  expect("${WORK}/clean.cpp" "${head}" false)
  file(WRITE "${repo}/untracked.txt" "not tracked\n")  # untracked files do not make it dirty
  generate("${WORK}/clean.cpp" "${repo}")
  expect("${WORK}/clean.cpp" "${head}" false)

  # Unchanged text: the file is not rewritten (its time stays).
  file(TIMESTAMP "${WORK}/clean.cpp" before "%Y%m%d%H%M%S")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E sleep 1.1)
  generate("${WORK}/clean.cpp" "${repo}")
  file(TIMESTAMP "${WORK}/clean.cpp" after "%Y%m%d%H%M%S")
  if(NOT before STREQUAL after)
    message(FATAL_ERROR "unchanged build info was rewritten (${before} -> ${after}): every build would recompile")
  endif()

  file(APPEND "${repo}/vendor/eostab/a.txt" "b\n")
  generate("${WORK}/dirty.cpp" "${repo}")
  expect("${WORK}/dirty.cpp" "${head}" true)
endif()

# 5. A packager's explicit commit wins, even over git.
generate("${WORK}/given.cpp" "${WORK}/tarball" -DEOSTAB_GIT_COMMIT=0123abcd)
expect("${WORK}/given.cpp" 0123abcd false)

# Install rules (EOSTAB_INSTALL, on for the top-level project), included by
# CMakeLists.txt:
#   bin/eostab                                   the program (EOSTAB_BUILD_CLI)
#   include/eostab/...                           every public header
#   lib/libeostab_AREA.a, lib/libeostab_ctrl.a   eostab::AREA (io, signal, sim, analysis, report, theory,
#                                                freq, ident, tune, pareto, paper), eostab::ctrl
#   lib/cmake/eostab/                            find_package(eostab CONFIG): eostab::core, ::ctrl, every
#                                                eostab::AREA, and eostab::eostab (all of them)
#   lib/pkgconfig/eostab.pc, eostab-ctrl.pc      pkg-config: the C++ library, the C API
#   share/eostab/scenarios/*.toml                the paper's scenarios (found by the program relative to itself)
#   share/eostab/scenarios/fronts/*.json         the shipped fronts (eostab pareto's default run) the paper's E rows read
#   share/eostab/log-formats/*.toml              the log formats of --log-format (eostab/io/log/format.hpp)
#   share/doc/eostab/                            README, LICENSE, CITATION.cff, CHANGELOG, docs/, examples/
include(CMakePackageConfigHelpers)

set(EOSTAB_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/eostab" CACHE STRING
    "where the CMake package files go, relative to the prefix")
mark_as_advanced(EOSTAB_INSTALL_CMAKEDIR)

# Two export sets, so that find_package(eostab COMPONENTS core ctrl) needs
# neither toml++ nor nlohmann_json (a firmware project's host tools).
install(TARGETS eostab_core eostab_ctrl EXPORT eostab-core-targets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT eostab_development)
# The simulator's libraries, an export set of their own (component "sim"): a
# program that only simulates needs neither Ceres nor NLopt nor Eigen.
set(EOSTAB_SIM_LIBRARIES eostab_io eostab_signal eostab_sim eostab_analysis eostab_report)
set(EOSTAB_ENGINE_LIBRARIES ${EOSTAB_LIBRARIES})
list(REMOVE_ITEM EOSTAB_ENGINE_LIBRARIES ${EOSTAB_SIM_LIBRARIES})
install(TARGETS ${EOSTAB_SIM_LIBRARIES} EXPORT eostab-sim-targets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT eostab_development)
install(TARGETS eostab ${EOSTAB_ENGINE_LIBRARIES} EXPORT eostab-targets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}" COMPONENT eostab_development)
install(DIRECTORY include/eostab DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}" COMPONENT eostab_development
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*.h")
install(EXPORT eostab-core-targets NAMESPACE eostab:: DESTINATION "${EOSTAB_INSTALL_CMAKEDIR}"
        COMPONENT eostab_development)
install(EXPORT eostab-sim-targets NAMESPACE eostab:: DESTINATION "${EOSTAB_INSTALL_CMAKEDIR}"
        COMPONENT eostab_development)
install(EXPORT eostab-targets NAMESPACE eostab:: DESTINATION "${EOSTAB_INSTALL_CMAKEDIR}"
        COMPONENT eostab_development)

configure_package_config_file(cmake/eostab-config.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/eostab-config.cmake"
                              INSTALL_DESTINATION "${EOSTAB_INSTALL_CMAKEDIR}")
# 0.x: a minor release may change the API, so only the same MAJOR.MINOR matches.
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/eostab-config-version.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/eostab-config.cmake" "${CMAKE_CURRENT_BINARY_DIR}/eostab-config-version.cmake"
        DESTINATION "${EOSTAB_INSTALL_CMAKEDIR}" COMPONENT eostab_development)

# pkg-config files, relocatable: the prefix is found from the .pc file's own
# folder (${pcfiledir}), as the program finds its data from its own.
set(EOSTAB_INSTALL_PKGCONFIGDIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
cmake_path(ABSOLUTE_PATH EOSTAB_INSTALL_PKGCONFIGDIR BASE_DIRECTORY "/eostab-prefix" OUTPUT_VARIABLE _eostab_pc_abs)
file(RELATIVE_PATH EOSTAB_PC_TO_PREFIX "${_eostab_pc_abs}" "/eostab-prefix")
string(REGEX REPLACE "/$" "" EOSTAB_PC_TO_PREFIX "${EOSTAB_PC_TO_PREFIX}")
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(EOSTAB_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
else()
  set(EOSTAB_PC_PREFIX "\${pcfiledir}/${EOSTAB_PC_TO_PREFIX}")
endif()
foreach(dir LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${dir}}")
    set(EOSTAB_PC_${dir} "${CMAKE_INSTALL_${dir}}")
  else()
    set(EOSTAB_PC_${dir} "\${prefix}/${CMAKE_INSTALL_${dir}}")
  endif()
endforeach()
foreach(pc eostab eostab-ctrl)
  configure_file("cmake/${pc}.pc.in" "${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/${pc}.pc" DESTINATION "${EOSTAB_INSTALL_PKGCONFIGDIR}"
          COMPONENT eostab_development)
endforeach()

if(TARGET eostab_cli)
  install(TARGETS eostab_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}" COMPONENT eostab_runtime)
endif()
install(DIRECTORY scenarios/ DESTINATION "${EOSTAB_INSTALL_DATADIR}/scenarios" COMPONENT eostab_runtime
        FILES_MATCHING PATTERN "*.toml" PATTERN "*.json" PATTERN "*.csv")  # fronts/*.json: the shipped fronts the E rows read; profiles/*.csv: the base-motion profiles the scenarios name
install(DIRECTORY log-formats/ DESTINATION "${EOSTAB_INSTALL_DATADIR}/log-formats" COMPONENT eostab_runtime
        FILES_MATCHING PATTERN "*.toml")
install(FILES README.md LICENSE CITATION.cff CHANGELOG.md DESTINATION "${CMAKE_INSTALL_DOCDIR}"
        COMPONENT eostab_runtime)
install(DIRECTORY docs/ DESTINATION "${CMAKE_INSTALL_DOCDIR}/docs" COMPONENT eostab_runtime)
install(DIRECTORY examples/ DESTINATION "${CMAKE_INSTALL_DOCDIR}/examples" COMPONENT eostab_development)

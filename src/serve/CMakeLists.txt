# eostab::serve (docs/serve.md): the page server as a library of its own, so
# the other libraries and what links only them (bindings, fuzzers) carry no
# HTTP or TLS dependency. Added from the top CMakeLists.txt after the
# eostab_cli target.
#
# cpp-httplib from Debian (libcpp-httplib-dev 0.11) is a compiled library built
# with OpenSSL, zlib and Brotli support: its header must be read with the same
# CPPHTTPLIB_*_SUPPORT definitions the library was built with, or the classes
# differ between the two (an ODR violation). pkg-config's cpp-httplib.pc
# carries exactly those definitions, so the target below uses it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
# zlib: the front (src/serve/front.cpp) inflates gzip and deflate request
# bodies itself, within --max-body.
find_package(ZLIB REQUIRED)

# The page's built bundle is committed in web/dist/ (built from web/src/ by
# esbuild: `npm --prefix web ci && npm --prefix web run build`), so building
# eostab needs no npm; .ci/browser.sh checks that web/dist matches web/src.
set(EOSTAB_PAGE_FILES  # URL path|file; the content type follows the file's extension
  "/|${PROJECT_SOURCE_DIR}/web/dist/index.html"
  "/app.js|${PROJECT_SOURCE_DIR}/web/dist/app.js"
  "/app.css|${PROJECT_SOURCE_DIR}/web/dist/app.css")
set(EOSTAB_EXAMPLE_FILES
  "sine-disturbed.toml|${PROJECT_SOURCE_DIR}/scenarios/sine-disturbed.toml"
  "step-disturbed.toml|${PROJECT_SOURCE_DIR}/scenarios/step-disturbed.toml"
  "step.toml|${PROJECT_SOURCE_DIR}/scenarios/step.toml")
set(embed_deps "")
foreach(entry IN LISTS EOSTAB_PAGE_FILES EOSTAB_EXAMPLE_FILES)
  string(REGEX REPLACE "^.*\\|" "" file "${entry}")
  list(APPEND embed_deps "${file}")
endforeach()
set(EOSTAB_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/serve_assets.cpp)
add_custom_command(
  OUTPUT ${EOSTAB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} "-DOUT=${EOSTAB_ASSETS_CPP}" "-DPAGE=${EOSTAB_PAGE_FILES}"
          "-DEXAMPLES=${EOSTAB_EXAMPLE_FILES}" -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${embed_deps} ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the page (web/dist) and the example scenarios"
  VERBATIM)
# One long literal per file: ISO C++ only promises 65536 characters.
set_source_files_properties(${EOSTAB_ASSETS_CPP} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")

file(GLOB EOSTAB_SERVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(eostab_serve STATIC ${EOSTAB_SERVE_SOURCES} ${EOSTAB_ASSETS_CPP})
add_library(eostab::serve ALIAS eostab_serve)
target_compile_options(eostab_serve PRIVATE ${EOSTAB_WARNINGS})
if(EOSTAB_UNITY_BUILD)
  set_target_properties(eostab_serve PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${EOSTAB_UNITY_BATCH_SIZE})
endif()
target_link_libraries(eostab_serve PUBLIC eostab_analysis eostab_report eostab_freq PRIVATE PkgConfig::HTTPLIB ZLIB::ZLIB)
target_link_libraries(eostab_cli PRIVATE eostab_serve)

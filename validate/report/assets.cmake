# Embeds the report's JavaScript libraries and its own page script/style into a generated source
# (report_assets.cpp in the build folder), so `aakd report` writes a self-contained HTML file with no run-time
# dependency on /usr/share/javascript. Included from validate/CMakeLists.txt.
#
# The libraries are Debian's packages (scripts/setup.sh installs them): libjs-three (three.js and its
# OrbitControls) and libjs-chart.js. Without them the build still succeeds outside CI, and `aakd report` says what
# to install; in CI a missing library is a configure error.
set(AAKD_REPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/report)
set(AAKD_JS_ROOT /usr/share/javascript)

# name | Debian package | file | license
set(AAKD_REPORT_LIBS
  "three.js|libjs-three|${AAKD_JS_ROOT}/three/three.min.js|MIT (Expat), Copyright 2010-2019 three.js authors"
  "OrbitControls|libjs-three|${AAKD_JS_ROOT}/three/examples/js/controls/OrbitControls.js|MIT (Expat), Copyright three.js authors"
  "Chart.js|libjs-chart.js|${AAKD_JS_ROOT}/chart.js/chart.min.js|MIT (Expat), Copyright 2014-2022 Chart.js Contributors")

set(AAKD_REPORT_ASSET_ARGS "")
set(AAKD_REPORT_ASSET_FILES "")
set(AAKD_REPORT_MISSING "")
foreach(entry ${AAKD_REPORT_LIBS})
  string(REPLACE "|" ";" fields "${entry}")
  list(GET fields 0 lib_name)
  list(GET fields 1 lib_package)
  list(GET fields 2 lib_file)
  list(GET fields 3 lib_license)
  set(lib_version "")
  if(EXISTS ${lib_file})
    execute_process(COMMAND dpkg-query -W -f=\${Version} ${lib_package}
                    OUTPUT_VARIABLE lib_version ERROR_QUIET RESULT_VARIABLE dpkg_rc)
    if(NOT dpkg_rc EQUAL 0)
      set(lib_version "unknown (not from a Debian package)")
    endif()
    list(APPEND AAKD_REPORT_ASSET_FILES ${lib_file})
  else()
    list(APPEND AAKD_REPORT_MISSING "${lib_package} (${lib_file})")
    set(lib_file "")
  endif()
  # Fields go to the script as one list element each: name, package, version, license, file ("" = missing).
  list(APPEND AAKD_REPORT_ASSET_ARGS "${lib_name}|${lib_package}|${lib_version}|${lib_license}|${lib_file}")
endforeach()

if(AAKD_REPORT_MISSING)
  list(JOIN AAKD_REPORT_MISSING ", " missing_text)
  if(DEFINED ENV{CI})
    message(FATAL_ERROR "the HTML report needs ${missing_text}: run scripts/setup.sh")
  endif()
  message(WARNING "the HTML report needs ${missing_text}: `aakd report` will refuse to run until you install them "
                  "(scripts/setup.sh) and re-run cmake")
endif()

set(AAKD_REPORT_PAGE_FILES ${AAKD_REPORT_DIR}/report.js ${AAKD_REPORT_DIR}/report.css)
set(AAKD_REPORT_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
# The library table travels to the build-time script in a file (a list does not survive a command line).
set(AAKD_REPORT_CONFIG ${CMAKE_CURRENT_BINARY_DIR}/report_assets_config.cmake)
set(config_text "")
foreach(entry ${AAKD_REPORT_ASSET_ARGS})
  string(APPEND config_text "list(APPEND LIBS [==[${entry}]==])\n")
endforeach()
file(CONFIGURE OUTPUT ${AAKD_REPORT_CONFIG} CONTENT "${config_text}" @ONLY)
add_custom_command(
  OUTPUT ${AAKD_REPORT_GENERATED}
  COMMAND ${CMAKE_COMMAND} -DCONFIG=${AAKD_REPORT_CONFIG} -DPAGE_JS=${AAKD_REPORT_DIR}/report.js
          -DPAGE_CSS=${AAKD_REPORT_DIR}/report.css -DOUT=${AAKD_REPORT_GENERATED}
          -P ${AAKD_REPORT_DIR}/embed_assets.cmake
  DEPENDS ${AAKD_REPORT_DIR}/embed_assets.cmake ${AAKD_REPORT_CONFIG} ${AAKD_REPORT_PAGE_FILES}
          ${AAKD_REPORT_ASSET_FILES}
  COMMENT "Embedding the report's JavaScript libraries and page assets"
  VERBATIM)
target_sources(aakd_validate PRIVATE ${AAKD_REPORT_GENERATED})
target_link_libraries(aakd_validate PRIVATE nlohmann_json::nlohmann_json)

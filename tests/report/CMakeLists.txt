# The HTML report: its data and errors (unit), and the page in headless Chromium (e2e, skipped without chromium).
set(AAKD_FLIP ${CMAKE_SOURCE_DIR}/tests/support/front_flip_trajectory.cpp)
aakd_test(test_report_data SOURCES test_report_data.cpp ${AAKD_FLIP}
          LIBS aakd_validate nlohmann_json::nlohmann_json LABELS unit)
find_package(PNG QUIET)
if(PNG_FOUND)
  aakd_test(test_report_browser SOURCES test_report_browser.cpp ${AAKD_FLIP} LIBS aakd_validate PNG::PNG LABELS e2e)
else()
  message(WARNING "libpng not found: the report's browser test is not built")
endif()
aakd_test(test_report_flags SOURCES test_report_flags.cpp LIBS aakd_validate nlohmann_json::nlohmann_json LABELS e2e)
if(TARGET test_report_flags AND TARGET aakd)
  add_dependencies(test_report_flags aakd)
endif()

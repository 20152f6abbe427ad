# reports/: reads results/*.h5, the fit output and reference_tables/, and writes the comparison.
file(GLOB BB_REPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bb_reports ${BB_REPORT_SOURCES})
target_include_directories(bb_reports PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bb_reports PUBLIC bb_metrics bb_io bb_reftables bb_fitting CLI11::CLI11
                      Boost::headers)
# plots.py is found beside the sources (override with $BB_PLOTS_SCRIPT); the committed trade-study
# copies in the source tree's experiments/tradeoff/ (override with --committed-tradeoff).
target_compile_definitions(bb_reports PRIVATE BB_REPORTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                           BB_SOURCE_DIR="${BB_SOURCE_DIR}")

# experiments/: the paper's case catalog as data, the flume scene builder, probes, results files,
# the sweep, and the `bafflebench` program that ties every stage together.
#
# metrics/ is the layer every later stage reads through (bb_metrics, no engine): the paper's
# constants, the case catalog, the probe and metric registry and the typed results file.
file(GLOB BB_METRICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/metrics/*.cpp)
add_library(bb_metrics ${BB_METRICS_SOURCES})
# GCC 12 vectorises std::complex multiplication (Eigen's FFT, the force peaks' smoothing) into
# vfmaddsub/vfmsubadd under -march=native in spite of -ffp-contract=off: 180 fused instructions,
# the only ones left in the program, and a native build's smoothed peaks differed from a
# non-native build's (scripts/portable_bits.sh). Not vectorised, it fuses nothing.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/metrics/smoothing.cpp PROPERTIES
                            COMPILE_OPTIONS -fno-tree-vectorize)
target_include_directories(bb_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/metrics)
target_compile_definitions(bb_metrics PRIVATE BB_SOURCE_DIR="${BB_SOURCE_DIR}")
target_link_libraries(bb_metrics PUBLIC bb_io bb_reftables Eigen3::Eigen)

file(GLOB BB_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bb_experiments ${BB_EXPERIMENT_SOURCES})
target_include_directories(bb_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(bb_experiments PRIVATE BB_SOURCE_DIR="${BB_SOURCE_DIR}")
target_link_libraries(bb_experiments PUBLIC bb_metrics bb_engine bb_fitting bb_reftables
                      CLI11::CLI11)
# The revision the binary is built from (build_revision.cmake), made at configure time and again
# at every build.
set(BB_REVISION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/build_revision.cpp)
set(BB_REVISION_CMD ${CMAKE_COMMAND} -DSRC=${BB_SOURCE_DIR} -DOUT=${BB_REVISION_CPP} -P
                    ${CMAKE_CURRENT_SOURCE_DIR}/build_revision.cmake)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated)
execute_process(COMMAND ${BB_REVISION_CMD})
add_custom_target(bb_build_revision COMMAND ${BB_REVISION_CMD} BYPRODUCTS ${BB_REVISION_CPP}
                  VERBATIM)
target_sources(bb_experiments PRIVATE ${BB_REVISION_CPP})
add_dependencies(bb_experiments bb_build_revision)

add_executable(bafflebench main.cpp)
target_link_libraries(bafflebench PRIVATE bb_experiments bb_engine_cli bb_fitting bb_reports)

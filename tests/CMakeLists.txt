# One test program per stage, from the .cpp files in tests/<stage>/. Files under
# tests/<stage>/heavy/ make a separate program labelled `heavy` (validation runs CI skips).
include(GoogleTest)

function(bb_test_area area)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(srcs)
    add_executable(test_${area} ${srcs})
    target_link_libraries(test_${area} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${area} PRIVATE BB_SOURCE_DIR="${BB_SOURCE_DIR}"
                               BB_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(test_${area} PROPERTIES LABELS "unit;${area}" DISCOVERY_TIMEOUT 60)
  endif()
  file(GLOB heavy CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/heavy/*.cpp)
  if(heavy)
    add_executable(test_${area}_heavy ${heavy})
    target_link_libraries(test_${area}_heavy PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${area}_heavy PRIVATE BB_SOURCE_DIR="${BB_SOURCE_DIR}"
                               BB_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(test_${area}_heavy PROPERTIES LABELS "heavy;${area}" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

bb_test_area(io bb_io)
bb_test_area(engine bb_engine)
bb_test_area(reference_tables bb_reftables)
bb_test_area(fitting bb_fitting)
bb_test_area(experiments bb_experiments)
bb_test_area(reports bb_reports bb_experiments)

# The end-to-end smoke through run -> fit -> report, and the resumable sweep (issue: make quick).
add_test(NAME e2e_smoke COMMAND ${CMAKE_SOURCE_DIR}/scripts/e2e_smoke.sh $<TARGET_FILE:bafflebench>)
set_tests_properties(e2e_smoke PROPERTIES LABELS "unit;e2e" TIMEOUT 600)

# The real program under a full disk, SIGTERM and SIGKILL to a sweep, and two sweeps at once.
add_test(NAME reliability_e2e COMMAND ${CMAKE_SOURCE_DIR}/scripts/reliability_e2e.sh $<TARGET_FILE:bafflebench>)
set_tests_properties(reliability_e2e PROPERTIES LABELS "unit;e2e" TIMEOUT 300)

# A real single-node Slurm (slurm-wlm + munge, started and stopped by the script) runs a job
# array through the generated scripts; when Slurm is not installed or not root it prints SKIP and
# exits 77, which CTest reports as "Skipped" (not "Passed").
add_test(NAME slurm_integration COMMAND ${CMAKE_SOURCE_DIR}/scripts/slurm_integration_test.sh
         $<TARGET_FILE:test_experiments>)
set_tests_properties(slurm_integration PROPERTIES LABELS "unit;integration" TIMEOUT 300 RUN_SERIAL TRUE
                     SKIP_RETURN_CODE 77)

# A second build of the same source without -march=native gives the native build's result files,
# bit for bit (issue 27, rule 1): scripts/portable_bits.sh builds it in build/portable (the first
# time a whole build of the program, so not in CI: labels heavy and portable; run it with
# `ctest -L portable`).
add_test(NAME portable_bits COMMAND ${CMAKE_SOURCE_DIR}/scripts/portable_bits.sh ${CMAKE_BINARY_DIR})
set_tests_properties(portable_bits PROPERTIES LABELS "heavy;portable" TIMEOUT 5400 RUN_SERIAL TRUE)

# The engine still makes the committed reference's numbers: scripts/reference_bits.sh reruns one
# reference case (mono-d16-a45-baffle, ~40 s) and needs every metric "the same number" in
# `reference --compare`. It guards a speed-up that must keep the bits; not in CI (labels heavy
# and reference: glibc's sin, cos and log pick their code for the CPU, so another machine may
# differ; `ctest -L reference`).
add_test(NAME reference_bits COMMAND ${CMAKE_SOURCE_DIR}/scripts/reference_bits.sh ${CMAKE_BINARY_DIR})
set_tests_properties(reference_bits PROPERTIES LABELS "heavy;reference" TIMEOUT 900)

# reports/reference/width-check-two-periods.txt is what scripts/width_check_two_periods.py prints
# from the committed reference, width check and noise model (a regenerated reference moves it).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME width_check_two_periods
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/width_check_two_periods.py --check)
set_tests_properties(width_check_two_periods PROPERTIES LABELS "unit" TIMEOUT 60)

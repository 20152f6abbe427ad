cmake_minimum_required(VERSION 3.25)
# C is enabled as well as CXX because FindHDF5 compiles a C probe.
project(bafflebench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(BB_NATIVE "Optimise for the building machine (-march=native)" ON)

add_compile_options(-Wall -Wextra)
# No FMA contraction, in every build: GCC fuses a * b + c into one rounding by default (even in
# ISO C++ mode) wherever the target has the instruction and wherever the surrounding code lets
# it, so the result bits would depend on the CPU (-march=native) and on the code around an
# expression. With contraction off they are a function of the source and its operation order.
add_compile_options(-ffp-contract=off)
if(BB_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(OpenMP REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Boost 1.74 REQUIRED CONFIG)  # Boost.Math quantiles (header-only)

# The source tree's reference_tables/ is where the published numbers live; the program finds it
# through this build-time definition unless --reference-dir or BAFFLEBENCH_REFERENCE_DIR says otherwise.
set(BB_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/reference_tables")
set(BB_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

add_subdirectory(engine)
add_subdirectory(reference_tables)
add_subdirectory(fitting)
add_subdirectory(experiments)
add_subdirectory(reports)

enable_testing()
add_subdirectory(tests)

# engine/: the DEM library. It knows nothing of baffles or of the paper.
#  io/      small file helpers shared by every stage (CSV, JSON, HDF5, user errors)
#  src/     particles, contact laws, neighbour search, walls, boundaries, integrator
#  cli/     the `scene` and `bench` subcommands
add_library(bb_io io/json.cpp io/csv.cpp io/h5.cpp io/overlaps.cpp io/partial_files.cpp
            io/atomic_write.cpp)
target_include_directories(bb_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(bb_io SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(bb_io PUBLIC ${HDF5_C_LIBRARIES} PRIVATE nlohmann_json::nlohmann_json)

file(GLOB BB_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(bb_engine ${BB_ENGINE_SOURCES})
target_include_directories(bb_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bb_engine PUBLIC bb_io OpenMP::OpenMP_CXX Eigen3::Eigen)

file(GLOB BB_ENGINE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(bb_engine_cli ${BB_ENGINE_CLI_SOURCES})
target_link_libraries(bb_engine_cli PUBLIC bb_engine CLI11::CLI11)

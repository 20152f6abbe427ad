# fitting/: the jet model (Eqs. 9, 18–21) written once, and the Ceres least-squares refits.
file(GLOB BB_FITTING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(bb_fitting ${BB_FITTING_SOURCES})
target_include_directories(bb_fitting PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(bb_fitting PUBLIC bb_metrics bb_io bb_reftables Ceres::ceres Eigen3::Eigen CLI11::CLI11
                      fmt::fmt)

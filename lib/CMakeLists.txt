# derrick::core: models, LTI tools, controllers, supervisors, simulation, metrics and file formats.
# Public dependency: Eigen only. Sources are globbed so that one concept = one file pair needs no CMake edit.
file(GLOB_RECURSE DERRICK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(derrick_core ${DERRICK_CORE_SOURCES})
derrick_export_library(derrick_core core)
set_target_properties(derrick_core PROPERTIES OUTPUT_NAME derrick_core POSITION_INDEPENDENT_CODE ON)
target_link_libraries(derrick_core PUBLIC Eigen3::Eigen)
target_compile_features(derrick_core PUBLIC cxx_std_20)
target_compile_options(derrick_core PRIVATE -Wall -Wextra)
# The CSV reader behind the `csv` scenario signal and the datasets (fast-cpp-csv-parser, header-only).
target_include_directories(derrick_core SYSTEM PRIVATE /usr/include/libfccp)
# The dataset importers of lib/io: MATLAB .mat files (matio) and WITSML XML (pugixml). Private: the
# public interface stays Eigen only (the static library still names them for the link). matio by its
# target (cmake/FindMatio.cmake), not a found path, which would be exported verbatim.
find_package(Matio REQUIRED)
find_package(pugixml REQUIRED)
target_link_libraries(derrick_core PRIVATE Matio::Matio pugixml::pugixml)

# derrick::core: models, LTI tools, controllers, supervisors, simulation, metrics and file formats.
# Public dependency: Eigen only. Sources are globbed so that one concept = one file pair needs no CMake edit.
file(GLOB_RECURSE DERRICK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(derrick_core ${DERRICK_CORE_SOURCES})
add_library(derrick::core ALIAS derrick_core)
set_target_properties(derrick_core PROPERTIES EXPORT_NAME core OUTPUT_NAME derrick_core POSITION_INDEPENDENT_CODE ON)
target_include_directories(derrick_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(derrick_core PUBLIC Eigen3::Eigen)
target_compile_features(derrick_core PUBLIC cxx_std_20)
target_compile_options(derrick_core PRIVATE -Wall -Wextra)
# The CSV reader behind the `csv` scenario signal and the datasets (fast-cpp-csv-parser, header-only).
target_include_directories(derrick_core SYSTEM PRIVATE /usr/include/libfccp)
# The dataset importers of lib/io: MATLAB .mat files (matio) and WITSML XML (pugixml). Private: the
# public interface stays Eigen only.
find_library(MATIO_LIBRARY matio REQUIRED)
find_package(pugixml REQUIRED)
target_link_libraries(derrick_core PRIVATE ${MATIO_LIBRARY} pugixml::pugixml)

install(TARGETS derrick_core EXPORT derrickTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/derrick DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

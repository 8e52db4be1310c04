# FindMatio: Matio::Matio (with the HDF5 it reads v7.3 files through) from matio.pc; libmatio-dev
# ships no CMake package. Installed with derrick: derrick::core links it for the .mat importer.
include(${CMAKE_CURRENT_LIST_DIR}/derrick_pkg_config_find.cmake)
derrick_find_with_pkg_config(Matio matio)

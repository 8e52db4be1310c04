# FindIpopt: Ipopt::Ipopt (headers, -DHAVE_CSTDDEF and its MUMPS/LAPACK link line) from ipopt.pc;
# coinor-libipopt-dev ships no CMake package. Installed with derrick: derrick::solvers links it.
include(${CMAKE_CURRENT_LIST_DIR}/derrick_pkg_config_find.cmake)
derrick_find_with_pkg_config(Ipopt ipopt)

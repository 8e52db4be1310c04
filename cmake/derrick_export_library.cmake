# derrick_export_library(<target> <name>): makes a library folder's <target> the installed
# derrick::<name>: the alias the tree links by, the export name, the public headers of
# <folder>/include (the source tree while building, PREFIX/include once installed) and their
# installation, and the library in the one export set, derrickTargets (top-level CMakeLists.txt).
# One function so that the four libraries cannot drift apart in how they are packaged.
function(derrick_export_library target name)
  add_library(derrick::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT derrickTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/derrick DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# derrick_find_with_pkg_config(<Package> <module>): the body of a Find<Package>.cmake for a library
# that Debian describes only by a pkg-config file. Defines the imported target <Package>::<Package>
# and <Package>_FOUND / <Package>_VERSION.
#
# Why a target made here rather than PkgConfig::<prefix> or the library's path: the exported derrick
# targets link it by this name, and the Find module is installed with the package, so every consumer
# re-resolves the name on its own machine and derrickTargets.cmake holds no path of the build
# machine. A macro, not a function, because pkg_check_modules and find_package_handle_standard_args
# report in the caller's scope.
macro(derrick_find_with_pkg_config package module)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(derrick_pc_${package} QUIET IMPORTED_TARGET ${module})
  endif()
  include(FindPackageHandleStandardArgs)
  find_package_handle_standard_args(${package}
    REQUIRED_VARS derrick_pc_${package}_LINK_LIBRARIES
    VERSION_VAR derrick_pc_${package}_VERSION)
  if(${package}_FOUND)
    set(${package}_VERSION ${derrick_pc_${package}_VERSION})
    if(NOT TARGET ${package}::${package})
      add_library(${package}::${package} INTERFACE IMPORTED)
      target_link_libraries(${package}::${package} INTERFACE PkgConfig::derrick_pc_${package})
    endif()
  endif()
endmacro()

# derrick::identification: datasets → output-error (transfer-function), Hammerstein–Wiener and
# Wiener–Hammerstein models, fitted on simulation error with Ceres (through derrick::solvers'
# least-squares adapters) and validated as MATLAB's compare does. Installed as derrick::identification.
file(GLOB_RECURSE DERRICK_IDENTIFICATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(derrick_identification STATIC ${DERRICK_IDENTIFICATION_SOURCES})
derrick_export_library(derrick_identification identification)
target_link_libraries(derrick_identification PUBLIC derrick_core derrick_solvers)
target_compile_options(derrick_identification PRIVATE -Wall -Wextra)

# libFuzzer targets, one per parser: fuzz/<format>_fuzz.cc defines LLVMFuzzerTestOneInput and feeds
# the bytes to the parser's from-text entry point; an InputError is the expected answer to bad
# input, anything else (a crash, a sanitizer report, a hang) is a bug.
#   cmake --preset fuzz && cmake --build build/fuzz && build/fuzz/fuzz/csv_fuzz -max_total_time=60
file(GLOB DERRICK_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
foreach(source ${DERRICK_FUZZ_TARGETS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE derrick_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# libFuzzer targets. An InputError is the expected answer to bad input; anything else (a crash, a
# sanitizer report, another exception, a hang) is a bug.
#   cmake --preset fuzz && cmake --build build/fuzz -j2 && build/fuzz/fuzz/csv_fuzz -max_total_time=60
#
# Parsers: fuzz/<format>_fuzz.cc feeds the bytes to the parser's from-text entry point.
file(GLOB DERRICK_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cc)
list(FILTER DERRICK_FUZZ_TARGETS EXCLUDE REGEX "_job_fuzz\\.cc$")
foreach(source ${DERRICK_FUZZ_TARGETS})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE derrick_core)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# Job files, one target per subcommand: fuzz/<subcommand>_job_fuzz.cc parses the bytes as a job
# file and reads it as that subcommand does before it runs (fuzz/job_fuzz.h); nothing is simulated,
# solved or written. They need the apps library (DERRICK_BUILD_APPS, ON in the fuzz preset).
# Seed corpora: <build>/fuzz/seeds/<subcommand>/ is made at configure time from examples/ and
# tests/job_corpus/<subcommand>/ (copies, so that libFuzzer's new inputs go to a corpus folder of
# its own, never into the sources); fuzz/job.dict holds the tables, keys and values of those jobs.
#   build/fuzz/fuzz/tune_job_fuzz -max_total_time=60 -timeout=10 -dict=fuzz/job.dict \
#       build/fuzz/fuzz/corpus/tune build/fuzz/fuzz/seeds/tune
# Known findings stop a plain run at once (the system toml++'s undefined behaviour on non-ASCII
# input, see fuzz/job_fuzz.h; optimize's seeds with a malformed rop_models.json): add -fork=1
# -ignore_crashes=1 to collect every finding in one run, -only_ascii=1 to fuzz past toml++'s.
if(TARGET derrick_app)
  set(DERRICK_JOB_CORPUS ${PROJECT_SOURCE_DIR}/tests/job_corpus)
  # Which examples seed which subcommand: the table that marks the job kind ([tune], [observers],
  # [[experiment]], [fit], [limits]); every other example is a simulate job.
  file(GLOB examples CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.toml)
  foreach(sub simulate tune identify observers fit_rop optimize)
    set(seeds_${sub} "")
  endforeach()
  foreach(example ${examples})
    file(READ ${example} text)
    set(sub simulate)
    if(text MATCHES "\n\\[tune\\]")
      set(sub tune)
    elseif(text MATCHES "\n\\[observers\\]")
      set(sub observers)
    elseif(text MATCHES "\n\\[\\[experiment\\]\\]")
      set(sub identify)
    elseif(text MATCHES "\n\\[fit\\]")
      set(sub fit_rop)
    elseif(text MATCHES "\n\\[limits\\]")
      set(sub optimize)
    endif()
    list(APPEND seeds_${sub} ${example})
  endforeach()
  foreach(sub simulate tune identify observers fit_rop optimize)
    set(target ${sub}_job_fuzz)
    add_executable(${target} ${sub}_job_fuzz.cc)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE derrick_app)
    target_compile_definitions(${target} PRIVATE DERRICK_FUZZ_JOB_DIR="${DERRICK_JOB_CORPUS}")
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)

    set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds/${sub})
    file(REMOVE_RECURSE ${seed_dir})
    file(MAKE_DIRECTORY ${seed_dir} ${CMAKE_CURRENT_BINARY_DIR}/corpus/${sub})
    if(seeds_${sub})
      file(COPY ${seeds_${sub}} DESTINATION ${seed_dir})
    endif()
    string(REPLACE "_" "-" corpus_sub ${sub})
    file(GLOB corpus_cases CONFIGURE_DEPENDS ${DERRICK_JOB_CORPUS}/${corpus_sub}/*.toml)
    if(corpus_cases)
      file(COPY ${corpus_cases} DESTINATION ${seed_dir})
    endif()
  endforeach()
endif()

# corpus.<subcommand>.<case>: the corpus of broken and hostile job files (tests/job_corpus/README.md),
# one test per case, each run by tests/job_corpus/run_case.cmake against the real `derrick` program
# in its own scratch folder. Every case asserts the CLI contract of DESIGN.md §5-§6 (exit 0, 1 or 2
# and never a crash or a hang; exit 2 names the file and the key or line and writes nothing; no file
# outside --out is created or changed) and the outcome its first comment lines declare.
#   ctest -L corpus            all of them        ctest -R 'corpus\.fit-rop\.'   one subcommand
if(TARGET derrick_cli)
  set(DERRICK_JOB_CORPUS ${CMAKE_CURRENT_LIST_DIR})
  foreach(sub simulate tune identify observers fit-rop optimize cli)
    file(GLOB cases CONFIGURE_DEPENDS ${DERRICK_JOB_CORPUS}/${sub}/*.toml)
    foreach(case ${cases})
      get_filename_component(name ${case} NAME_WE)
      add_test(NAME corpus.${sub}.${name}
        COMMAND ${CMAKE_COMMAND}
          -DEXE=$<TARGET_FILE:derrick_cli>
          -DCASE=${case}
          -DSUB=${sub}
          -DDATA=${DERRICK_JOB_CORPUS}/data
          -DWORK=${PROJECT_BINARY_DIR}/tests/job_corpus_work/${sub}/${name}
          -P ${DERRICK_JOB_CORPUS}/run_case.cmake)
      # The runner reports a run longer than 120 s as a hang (CASE_TIMEOUT); this is only the backstop.
      set_tests_properties(corpus.${sub}.${name} PROPERTIES LABELS corpus TIMEOUT 600)
    endforeach()
  endforeach()
endif()

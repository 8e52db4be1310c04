# ARGS (a subcommand and its job, ;-separated) without MPI and under `MPIRUN -np NP`: the same
# exit code and summary.json equal in every value but the timings (COMPARE, compare_summaries.cc),
# bit for bit; under mpirun summary.json names NP ranks (NP > 1), and the ranks other than 0 leave
# nothing in the temporary folder they write into.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/tmp)
separate_arguments(flags UNIX_COMMAND "${MPI_FLAGS}")
set(common --quiet --plots none --threads 1)
execute_process(COMMAND ${BIN} ${ARGS} --out ${WORK}/plain ${common} RESULT_VARIABLE plain_code
                OUTPUT_QUIET ERROR_QUIET)
set(ENV{TMPDIR} ${WORK}/tmp)
execute_process(COMMAND ${MPIRUN} ${flags} -np ${NP} ${BIN} ${ARGS} --out ${WORK}/mpi ${common}
                RESULT_VARIABLE mpi_code OUTPUT_QUIET ERROR_VARIABLE mpi_err)
if(NOT plain_code EQUAL mpi_code OR plain_code GREATER 1)
  message(FATAL_ERROR "exit codes: without MPI ${plain_code}, with ${NP} ranks ${mpi_code}\n${mpi_err}")
endif()
execute_process(COMMAND ${COMPARE} ${WORK}/plain/summary.json ${WORK}/mpi/summary.json RESULT_VARIABLE same
                OUTPUT_VARIABLE differences)
if(NOT same EQUAL 0)
  message(FATAL_ERROR "the summary under ${NP} ranks differs from the run without MPI:\n${differences}")
endif()
file(READ ${WORK}/mpi/summary.json summary)
if(NP GREATER 1)
  string(JSON ranks GET "${summary}" cluster ranks)
  string(JSON evaluations GET "${summary}" cluster distributed_evaluations)
  string(JSON received GET "${summary}" cluster rank0_messages_received)
  if(NOT ranks EQUAL NP OR NOT received GREATER 0)
    message(FATAL_ERROR "summary.json's cluster record: ${ranks} ranks (expected ${NP}), ${received} messages received")
  endif()
  message(STATUS "${NP} ranks: ${evaluations} shared evaluations, ${received} messages to rank 0")
endif()
file(GLOB left ${WORK}/tmp/*)
if(left)
  message(FATAL_ERROR "the ranks left files in their temporary folder: ${left}")
endif()
file(REMOVE_RECURSE ${WORK})

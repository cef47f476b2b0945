# Tests mirror src/: tests/<stage>/test_*.cpp form one Catch2 executable per stage, so CTest
# lists every case (catch_discover_tests). Slow cases carry the [slow] tag.
include(Catch)

add_library(ddem_test_main OBJECT catch_main.cpp)
target_link_libraries(ddem_test_main PUBLIC Catch2::Catch2)
ddem_settings(ddem_test_main)
# Catch2's own std::regex use trips GCC 12's -Wmaybe-uninitialized inside libstdc++ headers when
# built with sanitizers (a known false positive); it is not our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(ddem_test_main PRIVATE -Wno-maybe-uninitialized)
endif()

set(DDEM_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/tests/data)

function(ddem_test_stage stage)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${stage} ${sources})
  target_link_libraries(test_${stage} PRIVATE ddem_test_main ddem_io Catch2::Catch2)
  target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${stage} PRIVATE
    DDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DDEM_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
    DDEM_BINARY="$<TARGET_FILE:ddem>")
  add_dependencies(test_${stage} ddem)
  ddem_settings(test_${stage})
  # --warn NoTests: a CTest entry that matches no case fails (exit 2) instead of passing with
  # "No test cases matched" (a case named with a ";" was split into two such entries).
  catch_discover_tests(test_${stage} TEST_PREFIX "${stage}: " EXTRA_ARGS --warn NoTests
                       PROPERTIES TIMEOUT 900)
endfunction()

foreach(stage core sample physics solve measure experiment study calibrate io cli)
  ddem_test_stage(${stage})
endforeach()

# The scene schema read by an independent validator (python3-jsonschema) and by ddem agree.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME "io: scene files: jsonschema and ddem agree"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/io/check_scene_schema.py
                   $<TARGET_FILE:ddem> ${PROJECT_SOURCE_DIR})
  set_tests_properties("io: scene files: jsonschema and ddem agree" PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The bad-input corpus (tests/data/bad/cases.json): expected exit code and message per case,
# nothing left behind.
if(Python3_Interpreter_FOUND)
  add_test(NAME "cli: bad-input corpus"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_bad_inputs.py
                   $<TARGET_FILE:ddem> ${PROJECT_SOURCE_DIR})
  set_tests_properties("cli: bad-input corpus" PROPERTIES TIMEOUT 900)
endif()

# mpirun -np 2 gives the same table as a local run (needs the MPI build).
if(DDEM_WITH_MPI)
  find_program(DDEM_MPIRUN NAMES mpirun mpiexec REQUIRED)
  add_test(NAME "cli: mpirun -np 2 ddem study gives the local table"
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_mpi.sh $<TARGET_FILE:ddem> ${DDEM_MPIRUN})
  set_tests_properties("cli: mpirun -np 2 ddem study gives the local table" PROPERTIES TIMEOUT 600)
endif()

# ddem export lammps, run by LAMMPS (Debian package lammps), measured by ddem wave-compare:
# speeds within 0.5 % and histories to round-off of ddem's own run (skipped without lmp).
if(Python3_Interpreter_FOUND)
  add_test(NAME "cli: lammps export: LAMMPS reproduces ddem's wave test"
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/check_lammps_export.py
                   $<TARGET_FILE:ddem> ${PROJECT_SOURCE_DIR})
  set_tests_properties("cli: lammps export: LAMMPS reproduces ddem's wave test" PROPERTIES
                       SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The libFuzzer harness over every reader (scripts/fuzz.sh SECONDS builds and runs it).
if(DDEM_FUZZ)
  add_executable(fuzz_readers fuzz/fuzz_readers.cpp)
  target_link_libraries(fuzz_readers PRIVATE ddem_io)
  ddem_settings(fuzz_readers)
  target_link_options(fuzz_readers PRIVATE -fsanitize=fuzzer)
endif()

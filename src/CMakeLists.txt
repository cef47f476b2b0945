# One static library per stage of the data flow; each links only to the stages before it.

# core/version.cpp is regenerated at every build so --version and provenance name the revision.
set(DDEM_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(ddem_version_stamp
  COMMAND ${CMAKE_COMMAND} -DOUT=${DDEM_VERSION_CPP} -DSRC=${PROJECT_SOURCE_DIR}
          -DGIT=${GIT_EXECUTABLE} -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/version_stamp.cmake
  BYPRODUCTS ${DDEM_VERSION_CPP}
  COMMENT "Stamping git revision")

# The scene schema is compiled into the binary: it is the one place that states the scene's
# structure, limits and defaults, and io/ validates against it at run time.
set(DDEM_SCHEMA_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/schemas.cpp)
file(GLOB DDEM_SCHEMAS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schemas/*.schema.json)
string(REPLACE ";" "|" DDEM_SCHEMA_LIST "${DDEM_SCHEMAS}")  # a ';' would split the argument
add_custom_command(OUTPUT ${DDEM_SCHEMA_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${DDEM_SCHEMA_CPP} "-DSCHEMAS=${DDEM_SCHEMA_LIST}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  DEPENDS ${DDEM_SCHEMAS} ${PROJECT_SOURCE_DIR}/cmake/embed_schemas.cmake
  COMMENT "Embedding schemas" VERBATIM)

ddem_stage(core DEPENDS OpenSSL::Crypto)
target_sources(ddem_core PRIVATE ${DDEM_VERSION_CPP})
add_dependencies(ddem_core ddem_version_stamp)
# core/data_dir.cpp falls back to the source tree's data/ for a build that is not installed.
target_compile_definitions(ddem_core PRIVATE DDEM_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data"
                                             DDEM_SOURCE_TABLES_DIR="${PROJECT_SOURCE_DIR}/results/tables")
ddem_stage(sample  DEPENDS ddem_core)
ddem_stage(physics DEPENDS ddem_sample Eigen3::Eigen)
ddem_stage(solve   DEPENDS ddem_physics Eigen3::Eigen Threads::Threads ddem::cholmod ddem::metis)
ddem_stage(measure DEPENDS ddem_solve)
ddem_stage(experiment DEPENDS ddem_measure)
ddem_stage(study   DEPENDS ddem_experiment)
if(DDEM_WITH_MPI)
  target_link_libraries(ddem_study PUBLIC MPI::MPI_CXX)
  target_compile_definitions(ddem_study PRIVATE DDEM_WITH_MPI)
endif()
# calibrate/ inverts the study tables with NLopt and verifies by running study points.
ddem_stage(calibrate DEPENDS ddem_study NLopt::nlopt)
ddem_stage(io      DEPENDS ddem_calibrate nlohmann_json::nlohmann_json)
target_sources(ddem_io PRIVATE ${DDEM_SCHEMA_CPP})
# libFuzzer's coverage instrumentation (tests/fuzz, scripts/fuzz.sh) where the readers are: io/.
# Only there: in the numerical stages it would slow the sanitizer suite built alongside ~3x.
if(DDEM_FUZZ)
  target_compile_options(ddem_io PRIVATE -fsanitize=fuzzer-no-link)
endif()

add_executable(ddem cli/main.cpp)
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
target_sources(ddem PRIVATE ${cli_sources})
target_link_libraries(ddem PRIVATE ddem_io CLI11::CLI11)
ddem_settings(ddem)
# ddem-calibrate: the calibration command as an executable of its own (same code as ddem calibrate).
add_executable(ddem-calibrate cli/ddem-calibrate/main.cpp cli/calibrate.cpp cli/exit_codes.cpp)
target_link_libraries(ddem-calibrate PRIVATE ddem_io CLI11::CLI11)
ddem_settings(ddem-calibrate)
install(TARGETS ddem ddem-calibrate RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION share/ddem/data)
# The shipped tables (core/data_dir.hpp tables_dir), when they have been made.
if(EXISTS ${PROJECT_SOURCE_DIR}/results/tables)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/results/tables/ DESTINATION share/ddem/tables
          FILES_MATCHING PATTERN "*.json" PATTERN "*.csv")
endif()
# studies/bench/ab-stepper.sh: another revision's stepper against this one, in one process.
set(DDEM_AB_BASE "" CACHE FILEPATH "A revision's solve/stepper.cpp in namespace ddem::ab_base (set by ab-stepper.sh)")
if(DDEM_AB_BASE)
  add_executable(ab_stepper EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/studies/bench/ab_stepper.cpp ${DDEM_AB_BASE})
  target_include_directories(ab_stepper PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(ab_stepper PRIVATE ddem_experiment)
  ddem_settings(ab_stepper)
endif()

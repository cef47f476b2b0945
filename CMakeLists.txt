cmake_minimum_required(VERSION 3.25)
project(ddem VERSION 0.1.0 LANGUAGES CXX)

# ddem: calibration of bonded-disc DEM / DDEM models of elastic solids.
# Data flow, one library per stage (src/<stage>): core -> sample -> physics -> solve
#   -> measure -> experiment -> study -> io -> cli.  Dependencies point one way only.

option(DDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DDEM_TSAN "Build with ThreadSanitizer (the stepper's thread team; CI runs its thread test so)" OFF)
option(DDEM_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DDEM_FUZZ "Build the libFuzzer harness tests/fuzz (needs clang: -DCMAKE_CXX_COMPILER=clang++)" OFF)
option(DDEM_WITH_MPI "Run studies over MPI ranks (mpirun -np N ddem study ...; Debian libopenmpi-dev)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(DDEM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DDEM_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++ (Debian: apt-get install clang)")
endif()

include(cmake/ddem_dependencies.cmake)
include(cmake/ddem_target.cmake)

add_subdirectory(src)

if(DDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

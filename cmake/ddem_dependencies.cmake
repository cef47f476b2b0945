# Every dependency is a Debian 12 package; a missing one is reported with the package to install.
macro(ddem_require package debian_package)
  find_package(${package} ${ARGN} CONFIG QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "ddem needs ${package}: install it with  apt-get install ${debian_package}")
  endif()
endmacro()

ddem_require(Eigen3 libeigen3-dev 3.4)
ddem_require(nlohmann_json nlohmann-json3-dev 3.10)
ddem_require(CLI11 libcli11-dev)
ddem_require(NLopt libnlopt-cxx-dev)
# OpenSSL's libcrypto for SHA-256 (input fingerprints, study point keys); CMake ships its finder.
find_package(OpenSSL QUIET COMPONENTS Crypto)
if(NOT OpenSSL_FOUND)
  message(FATAL_ERROR "ddem needs OpenSSL's libcrypto: install it with  apt-get install libssl-dev")
endif()
if(DDEM_BUILD_TESTS)
  ddem_require(Catch2 catch2 2)
endif()

find_package(Threads REQUIRED)  # the stepper's threads (solve/stepper.hpp) and the study runner's

find_package(Git QUIET)

if(DDEM_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C API from C++; not the deprecated C++ bindings
  find_package(MPI QUIET COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "DDEM_WITH_MPI needs MPI: install it with  apt-get install libopenmpi-dev openmpi-bin")
  endif()
endif()

# CHOLMOD (SuiteSparse) for the static solver's supernodal Cholesky factorisation, and METIS for
# its nested-dissection ordering of the particle graph (solve/static_solver.cpp). Debian 12's
# SuiteSparse 5 ships no CMake package: found by header and library.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig)
if(NOT CHOLMOD_INCLUDE_DIR OR NOT CHOLMOD_LIBRARY OR NOT SUITESPARSECONFIG_LIBRARY)
  message(FATAL_ERROR "ddem needs CHOLMOD: install it with  apt-get install libsuitesparse-dev")
endif()
add_library(ddem::cholmod INTERFACE IMPORTED)
target_include_directories(ddem::cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(ddem::cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})
find_path(METIS_INCLUDE_DIR metis.h)
find_library(METIS_LIBRARY metis)
if(NOT METIS_INCLUDE_DIR OR NOT METIS_LIBRARY)
  message(FATAL_ERROR "ddem needs METIS: install it with  apt-get install libmetis-dev")
endif()
add_library(ddem::metis INTERFACE IMPORTED)
target_include_directories(ddem::metis SYSTEM INTERFACE ${METIS_INCLUDE_DIR})
target_link_libraries(ddem::metis INTERFACE ${METIS_LIBRARY})
# OpenBLAS (threaded build, run on one thread by the static solver) as the system BLAS that
# CHOLMOD calls: 2-3x faster supernodal factorisations than the reference BLAS. Only a speed
# matter, so a build without it goes on with a warning.
find_library(OPENBLAS_LIBRARY NAMES libopenblas.so.0 openblas PATH_SUFFIXES openblas-pthread)
if(NOT OPENBLAS_LIBRARY)
  message(WARNING "OpenBLAS not found: the static solver factorises 2-3x slower with the "
                  "reference BLAS (apt-get install libopenblas0-pthread)")
endif()

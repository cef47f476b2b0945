# Per-target settings shared by every ddem library, executable and test.
function(ddem_settings target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  # -fno-math-errno: std::sqrt without the errno branch (nothing reads errno), so that loops
  # over bonds vectorise (solve/stepper.cpp); the results are the same. -ffp-contract=off: no
  # fused multiply-adds where the target has them (the stepper's AVX-512 clones, or a build
  # with -march flags), so that every build does the same IEEE operations: the same bits.
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno -ffp-contract=off)
  if(DDEM_SANITIZE)
    # float-cast-overflow is not part of GCC's -fsanitize=undefined: a double too large for its
    # integer (a step count, an index) must be caught too.
    target_compile_options(${target} PUBLIC -fsanitize=address,undefined,float-cast-overflow
                                            -fno-omit-frame-pointer
                                            -fno-sanitize-recover=undefined,float-cast-overflow)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined,float-cast-overflow)
  endif()
  if(DDEM_TSAN)
    target_compile_options(${target} PUBLIC -fsanitize=thread -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=thread)
  endif()
endfunction()

# ddem_stage(name DEPENDS other_stages...): a static library made of src/<name>/*.cpp.
function(ddem_stage name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(ddem_${name} STATIC ${sources})
  target_include_directories(ddem_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  foreach(dep IN LISTS ARG_DEPENDS)
    target_link_libraries(ddem_${name} PUBLIC ${dep})
  endforeach()
  ddem_settings(ddem_${name})
endfunction()

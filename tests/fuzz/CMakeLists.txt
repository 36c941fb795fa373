# The fuzz harness over the input readers (readers_fuzz.cpp), built two ways:
#  * fuzz_regression (every build with tests): the harness with a small main that replays the files of
#    tests/fuzz/regression/ and tests/fuzz/seeds/ -- a ctest test, strict: a finding there fails it;
#  * screwprop_fuzz (SCREWPROP_FUZZ=ON, clang only): the harness linked with libFuzzer. The fuzz preset
#    compiles everything with -fsanitize=fuzzer-no-link,address,undefined; the fuzzer's own main comes in here.

function(screwprop_fuzz_harness name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE screwprop_lib screwprop_warnings)
  target_compile_definitions(${name} PRIVATE SCREWPROP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

if(SCREWPROP_BUILD_TESTS)
  screwprop_fuzz_harness(fuzz_regression readers_fuzz.cpp standalone_main.cpp)
  add_test(NAME fuzz.regression_corpus
           COMMAND fuzz_regression ${CMAKE_CURRENT_SOURCE_DIR}/regression ${CMAKE_CURRENT_SOURCE_DIR}/seeds)
  set_tests_properties(fuzz.regression_corpus PROPERTIES ENVIRONMENT "SCREWPROP_FUZZ_STRICT=1" TIMEOUT 300)
endif()

if(SCREWPROP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SCREWPROP_FUZZ needs clang (libFuzzer): use the fuzz preset (clang++-14)")
  endif()
  screwprop_fuzz_harness(screwprop_fuzz readers_fuzz.cpp)
  target_compile_options(screwprop_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(screwprop_fuzz PRIVATE -fsanitize=fuzzer)
endif()

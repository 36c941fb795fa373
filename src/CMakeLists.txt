# One library per area, stacked in layers (docs/model.md#layout):
#
#   model                      geometry, steady state, stress, payload, the key table
#   optimize  simulate         the design NLP and its solvers; the transient replay       (on model)
#   config                     problem, substrate, optimize-section, replay and manifest files (on optimize, simulate)
#   study  report  io          sweeps; JSON writers and text tables; atomic files         (on config)
#   batch                      the runner of manifests, uncertainty studies               (on all of the above)
#   cli                        the screwprop program
#
# Each area sees only its own headers and those of the areas it links: the include root of an area is a
# folder in the build tree that holds just that area's header folder, so a header that climbs a floor does
# not compile. Third-party libraries are PRIVATE wherever no public header needs them.

set(SCREWPROP_AREA_INCLUDES ${CMAKE_BINARY_DIR}/area-includes)

# screwprop_area(NAME SOURCES... [PUBLIC deps...] [PRIVATE deps...] [VERSION]): the library screwprop_NAME.
function(screwprop_area name)
  cmake_parse_arguments(ARG "VERSION" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(root ${SCREWPROP_AREA_INCLUDES}/${name})
  file(MAKE_DIRECTORY ${root}/screwprop)
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/include/screwprop/${name} ${root}/screwprop/${name} SYMBOLIC)
  add_library(screwprop_${name} STATIC ${ARG_SOURCES})
  target_include_directories(screwprop_${name} PUBLIC ${root})
  if(ARG_VERSION)
    target_include_directories(screwprop_${name} PRIVATE ${CMAKE_BINARY_DIR}/generated)
  endif()
  target_link_libraries(screwprop_${name} PUBLIC ${ARG_PUBLIC} PRIVATE ${ARG_PRIVATE} screwprop_warnings)
endfunction()

find_package(Threads REQUIRED)

screwprop_area(model
  SOURCES model/keys.cpp model/geometry.cpp model/stress.cpp model/check.cpp model/payload.cpp
          model/terramechanics.cpp model/traction_curve.cpp model/design_batch.cpp model/kernel/batch_kernel.cpp
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt Boost::headers hwy::hwy)
# The kernel's own headers (src/model/kernel), and no FMA contraction in it: each lane keeps the scalar
# reference's roundings (docs/performance.md).
target_include_directories(screwprop_model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set_source_files_properties(model/kernel/batch_kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# Sanitizer builds (the asan and fuzz presets) compile the kernel for the baseline SIMD target only and without
# instrumentation: under ASan + UBSan clang spends over a quarter of an hour and gigabytes on this one file of
# inlined SIMD lanes. The release build tests the kernel on every target against the scalar path, which the
# sanitizer builds do instrument (docs/performance.md).
option(SCREWPROP_SANITIZER_BUILD "batch kernel: baseline SIMD target only, not instrumented (sanitizer presets)" OFF)
if(SCREWPROP_SANITIZER_BUILD)
  set_property(SOURCE model/kernel/batch_kernel.cpp APPEND PROPERTY COMPILE_DEFINITIONS HWY_COMPILE_ONLY_STATIC=1)
  set_property(SOURCE model/kernel/batch_kernel.cpp APPEND PROPERTY COMPILE_OPTIONS -fno-sanitize=all)
endif()
screwprop_area(optimize
  SOURCES optimize/solver.cpp optimize/ipopt_solver.cpp optimize/nlopt_solver.cpp optimize/design_problem.cpp
          optimize/design_optimizer.cpp
  PUBLIC screwprop_model
  PRIVATE fmt::fmt NLopt::nlopt PkgConfig::IPOPT)
screwprop_area(simulate
  SOURCES simulate/motor_command.cpp simulate/planar_model.cpp simulate/replay.cpp simulate/verification.cpp
  PUBLIC screwprop_model nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt SUNDIALS::cvode)
screwprop_area(config
  SOURCES config/errors.cpp config/quantity.cpp config/problem_file.cpp config/optimize_section.cpp
          config/replay_file.cpp config/manifest_file.cpp config/yaml_reading.cpp config/design_json.cpp
          config/measurement_csv.cpp config/numeric_keys.cpp
  PUBLIC screwprop_optimize screwprop_simulate
  PRIVATE fmt::fmt yaml-cpp)
screwprop_area(io SOURCES io/atomic_file.cpp io/journal_file.cpp)
screwprop_area(study
  SOURCES study/sweep.cpp study/substrate_fit.cpp study/design_points.cpp study/tradeoff.cpp
  PUBLIC screwprop_config
  PRIVATE fmt::fmt Boost::headers)
screwprop_area(report
  SOURCES report/json.cpp report/table.cpp
  PUBLIC screwprop_config nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt
  VERSION)
screwprop_area(batch
  SOURCES batch/manifest_validation.cpp batch/case_inputs.cpp batch/case_file.cpp batch/uncertainty.cpp
          batch/batch_runner.cpp
  PUBLIC screwprop_config
  PRIVATE screwprop_study screwprop_report screwprop_io fmt::fmt nlohmann_json::nlohmann_json Boost::headers
          Threads::Threads
  VERSION)

# Everything, for the tests and benchmarks.
add_library(screwprop_lib INTERFACE)
target_link_libraries(screwprop_lib INTERFACE screwprop_batch screwprop_study screwprop_report screwprop_io
                                              fmt::fmt nlohmann_json::nlohmann_json)

add_executable(screwprop
  cli/main.cpp
  cli/command_check.cpp
  cli/command_sweep.cpp
  cli/command_optimize.cpp cli/command_tradeoff.cpp
  cli/command_replay.cpp
  cli/command_batch.cpp
  cli/command_traction.cpp
  cli/command_fit_substrate.cpp
)
target_include_directories(screwprop PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(screwprop PRIVATE screwprop_batch screwprop_study screwprop_report screwprop_io CLI11::CLI11
                                        fmt::fmt screwprop_warnings)

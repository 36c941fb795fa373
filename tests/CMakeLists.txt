find_package(GTest REQUIRED)
include(GoogleTest)

# screwprop_test(NAME SOURCES... [RUNS_BINARY] [SERIAL]): a GoogleTest program on the library, with the source
# folder known to it; RUNS_BINARY also gives it the path of the screwprop program it runs.
function(screwprop_test name)
  cmake_parse_arguments(ARG "RUNS_BINARY;SERIAL" "" "" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE screwprop_lib GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE SCREWPROP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(ARG_RUNS_BINARY)
    target_compile_definitions(${name} PRIVATE SCREWPROP_BINARY="$<TARGET_FILE:screwprop>")
    add_dependencies(${name} screwprop)
  endif()
  if(ARG_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

screwprop_test(model_tests model/geometry_test.cpp model/steady_state_test.cpp model/stress_test.cpp model/payload_test.cpp
               model/terramechanics_test.cpp model/traction_curve_test.cpp model/design_batch_test.cpp)
target_link_libraries(model_tests PRIVATE hwy::hwy)  # pins the kernel's dispatch to each target (design_batch_test)
screwprop_test(config_tests config/quantity_test.cpp config/problem_file_test.cpp)
screwprop_test(io_tests io/atomic_file_test.cpp)
screwprop_test(optimize_tests optimize/solver_test.cpp optimize/design_problem_test.cpp
               optimize/constraint_report_test.cpp optimize/reliability_test.cpp)
screwprop_test(simulate_tests simulate/replay_test.cpp)
screwprop_test(study_tests study/substrate_fit_test.cpp study/tradeoff_test.cpp study/sweep_stream_test.cpp
               study/design_points_test.cpp)
screwprop_test(batch_tests batch/batch_test.cpp batch/uncertainty_test.cpp RUNS_BINARY SERIAL)  # kills and interrupts its own batches
screwprop_test(cli_tests cli/cli_test.cpp cli/optimize_hardening_test.cpp cli/model_hardening_test.cpp
               cli/tier_input_test.cpp cli/traction_test.cpp cli/fit_substrate_test.cpp cli/keys_and_tradeoff_test.cpp
               RUNS_BINARY)

# The CLI against an independent NumPy implementation of the spec (tests/reference/spec_reference.py).
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(DEBIAN_PYTHON)
  add_test(NAME reference.check_and_payload_agree_with_numpy
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/compare_cli.py
                   $<TARGET_FILE:screwprop> ${CMAKE_SOURCE_DIR}/problems/paper_maarco.yaml 160)
  # The terramechanics tier against an independent SciPy implementation of its spec
  # (tests/reference/tier_reference.py: quad for the Bekker integral, brentq for the roots, bisection for the payload).
  add_test(NAME reference.terramechanics_agrees_with_python
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/compare_tier_cli.py
                   $<TARGET_FILE:screwprop> ${CMAKE_SOURCE_DIR}/problems/paper_maarco.yaml 96)
  # The pure functions of scripts/validation_study.py (root finding, axis sensitivity, input parsing).
  add_test(NAME validation_study.pure_functions
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/validation/test_validation_study.py)
  # docs/config.md's key tables are `screwprop keys --markdown`, README's exit codes `screwprop --help`'s
  # (scripts/docs_tables.py --write regenerates them).
  add_test(NAME docs.tables_from_the_program
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/docs_tables.py --check --bin $<TARGET_FILE:screwprop>)
  # Figures of the docs that describe results are read from results/ (scripts/docs_numbers.py), and the
  # tables of docs/benchmarks.md from the stored run in results/benchmarks/ (scripts/benchmark_report.py;
  # neither reruns anything: they render the stored files and compare).
  # The DEM test rig (scripts/dem/, docs/dem.md): the STL generator and the steady-window estimator against
  # closed forms, bad campaign files (exit 2 naming the key), and the whole pipeline on a tiny bed with
  # Debian's liggghts (tests/dem/smoke_campaign.yaml).
  foreach(dem_test drive_mesh steady campaign_file smoke)
    add_test(NAME dem.${dem_test}
             COMMAND ${DEBIAN_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/dem/test_${dem_test}.py)
    set_tests_properties(dem.${dem_test} PROPERTIES
      ENVIRONMENT "SCREWPROP_CLI=$<TARGET_FILE:screwprop>;PYTHONDONTWRITEBYTECODE=1;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mpl-dem-${dem_test}")
  endforeach()
  add_test(NAME docs.numbers_from_results
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/docs_numbers.py --check)
  add_test(NAME docs.benchmark_tables_from_the_stored_run
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/benchmark_report.py --check)
  # docs/model.md's what-binds counts against the blade-force window found directly (SciPy).
  add_test(NAME docs.what_binds_is_the_blade_force_window_edge
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_what_binds.py)
  set_tests_properties(docs.numbers_from_results docs.benchmark_tables_from_the_stored_run
                       docs.what_binds_is_the_blade_force_window_edge PROPERTIES
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  # Every shell block of README.md and docs/*.md runs as written in a scratch copy of the repository, its
  # shown output checked (tests/docs/run_doc_blocks.py, docs/testing-docs.md); the runner itself fails on
  # fixture docs that drift. Two docs at a time: it takes both cores.
  add_test(NAME docs.runner_catches_drift
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_run_doc_blocks.py ${CMAKE_BINARY_DIR})
  if(TARGET screwprop_python)
    add_test(NAME docs.blocks_run_as_written
             COMMAND ${DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doc_blocks.py --build ${CMAKE_BINARY_DIR} --jobs 2)
    set_tests_properties(docs.blocks_run_as_written PROPERTIES PROCESSORS 2 TIMEOUT 600)
  endif()
  set_tests_properties(docs.runner_catches_drift PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  # The vectorised NumPy peer of benchmarks/peers/ (what the kernel is timed against) computes what `sweep` and
  # `check` compute: the paper grid under all 16 option sets, to 1e-9 relative.
  add_test(NAME peers.agree_with_sweep_and_check
           COMMAND ${DEBIAN_PYTHON} ${CMAKE_SOURCE_DIR}/benchmarks/peers/test_peer.py $<TARGET_FILE:screwprop>)
  set_tests_properties(peers.agree_with_sweep_and_check PROPERTIES ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
endif()

# The Python module (python/, docs/python.md) with pytest, one ctest per test file: every API call, the CLI's
# --json to the last bit, exact gradients against central differences, bad input, threads.
if(TARGET screwprop_python)
  file(GLOB SCREWPROP_PYTHON_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(test_file ${SCREWPROP_PYTHON_TESTS})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
             COMMAND ${SCREWPROP_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file})
    set_tests_properties(python.${test_name} PROPERTIES
      ENVIRONMENT "PYTHONPATH=${SCREWPROP_PYTHON_MODULE_DIR};SCREWPROP_CLI=$<TARGET_FILE:screwprop>;SCREWPROP_SOURCE=${CMAKE_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# Layers are a build fact: a header that climbs a floor does not compile (src/CMakeLists.txt). Each probe is
# an object library outside the default build; ctest builds it and expects the build to fail, beside a
# control probe that must build.
function(screwprop_layer_probe name source area expect_failure)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL layers/${source})
  target_link_libraries(${name} PRIVATE screwprop_${area})
  add_test(NAME layers.${name}
           COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target ${name})
  set_tests_properties(layers.${name} PROPERTIES WILL_FAIL ${expect_failure} RUN_SERIAL TRUE)
endfunction()
screwprop_layer_probe(model_cannot_include_config model_includes_config.cpp model TRUE)
screwprop_layer_probe(optimize_cannot_include_batch optimize_includes_batch.cpp optimize TRUE)
screwprop_layer_probe(batch_cannot_include_cli batch_includes_cli.cpp batch TRUE)
screwprop_layer_probe(model_sees_its_own_headers model_includes_model.cpp model FALSE)

if(TARGET screwprop_python)
  # scripts/examples/quickstart.py (docs/python.md) runs, so that it cannot rot; its map goes to the build tree.
  add_test(NAME python.quickstart
           COMMAND ${SCREWPROP_PYTHON_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/examples/quickstart.py ${CMAKE_CURRENT_BINARY_DIR}/quickstart_map.png)
  set_tests_properties(python.quickstart PROPERTIES ENVIRONMENT "PYTHONPATH=${SCREWPROP_PYTHON_MODULE_DIR};PYTHONDONTWRITEBYTECODE=1")
endif()

# scripts/slurm/ under a real single-node Slurm cluster that the test starts on localhost (Debian's slurm-wlm
# and munge; skipped, exit code 77, without them). Serial: its array tasks need the machine's cores.
add_test(NAME slurm.array_merge_and_resume_on_a_local_cluster
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_cluster_test.sh $<TARGET_FILE:screwprop>)
set_tests_properties(slurm.array_merge_and_resume_on_a_local_cluster PROPERTIES
                     RUN_SERIAL TRUE TIMEOUT 300 SKIP_RETURN_CODE 77)

find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

set(SLITMAP_CORPUS_DIR "${CMAKE_SOURCE_DIR}/../shared/meshes")

# Per-test timeout: the sanitizer build (SLITMAP_FUZZ, tools/sanitize.sh) runs 5-8x slower
# (Atlas.CorpusTexturedScansRoundTrip: 34 s in Release, 210-300 s under ASan + UBSan;
# Displacement.CorpusScans...: 437 s in one CI run, over 700 s in the next on this VM).
if(SLITMAP_FUZZ)
  set(SLITMAP_TEST_TIMEOUT 2400)
else()
  set(SLITMAP_TEST_TIMEOUT 300)
endif()

function(slitmap_test name)
  add_executable(${name} ${name}.cpp ${CMAKE_SOURCE_DIR}/src/cli/single_thread_env.cpp)
  target_link_libraries(${name} PRIVATE slitmap_core GTest::gtest_main TinyGLTF::TinyGLTF)
  target_compile_options(${name} PRIVATE ${SLITMAP_WARNINGS})
  target_compile_definitions(${name} PRIVATE
    SLITMAP_CORPUS_DIR="${SLITMAP_CORPUS_DIR}"
    SLITMAP_CLI="$<TARGET_FILE:slitmap>"
    SLITMAP_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_dependencies(${name} slitmap)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${SLITMAP_TEST_TIMEOUT})
endfunction()

slitmap_test(test_mesh_io)
slitmap_test(test_mesh_clean)
slitmap_test(test_topology)
slitmap_test(test_slit_map)
slitmap_test(test_sparse_solver)
slitmap_test(test_accuracy)
slitmap_test(test_cli)
slitmap_test(test_corpus)
slitmap_test(test_quad)
slitmap_test(test_adaptive_grid)
slitmap_test(test_atlas)
target_link_libraries(test_atlas PRIVATE slitmap_image)
slitmap_test(test_materials)
target_link_libraries(test_materials PRIVATE slitmap_image)
slitmap_test(test_atomic_file)
slitmap_test(test_file_refs)
slitmap_test(test_fold_untangle)
slitmap_test(test_even_layout)
slitmap_test(test_layout_coarsen)
target_link_libraries(test_even_layout PRIVATE slitmap_image)
slitmap_test(test_memory_budget)
target_link_libraries(test_memory_budget PRIVATE slitmap_image)
slitmap_test(test_displacement)
target_link_libraries(test_displacement PRIVATE slitmap_image)
slitmap_test(test_fuzz_regressions)
target_link_libraries(test_fuzz_regressions PRIVATE slitmap_image)

# The include graph follows the stages (docs/architecture.md): no upward #include.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Layers.NoUpwardInclude COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_layers.py ${CMAKE_SOURCE_DIR})
  # The stages whose long functions were split along their steps stay split (~80 lines).
  add_test(NAME Layers.ShortFunctionsInSplitStages COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/function_lengths.py
           --max 85 src/repair src/map src/atlas WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()

# samples/ is reproducible: regenerating it gives the committed bytes.
add_test(NAME Samples.RegenerateIdentical
  COMMAND sh -c "rm -rf samples_check && $<TARGET_FILE:slitmap_samples> samples_check >/dev/null && diff -r samples_check ${CMAKE_SOURCE_DIR}/samples && echo samples identical"
  WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# The Python module (pytest from Debian, on Debian's python3, the interpreter it is built for).
if(SLITMAP_PYTHON_BUILT)
  add_test(NAME Python.Module COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.Module PROPERTIES TIMEOUT ${SLITMAP_TEST_TIMEOUT} ENVIRONMENT
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SLITMAP_CLI=$<TARGET_FILE:slitmap>;SLITMAP_SOURCE_DIR=${CMAKE_SOURCE_DIR};SLITMAP_CORPUS_DIR=${SLITMAP_CORPUS_DIR}")
endif()

# The independent atlas measure of tools/bench_uv.sh (uv_stats.mjs) against hand-worked values.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME UvStats.HandWorkedValues COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_SOURCE_DIR}/tools/clients/uv_stats.test.mjs)
endif()

# Tests mirror the tree. Labels: unit (no GL), render (headless GL through EGL), cli.
include(GoogleTest)

# Plugin libraries for the registry tests.
add_library(hdgltf_test_plugin_good MODULE support/testPlugins.cpp)
target_compile_definitions(hdgltf_test_plugin_good PRIVATE HDGLTF_TEST_PLUGIN_GOOD)
add_library(hdgltf_test_plugin_badversion MODULE support/testPlugins.cpp)
target_compile_definitions(hdgltf_test_plugin_badversion PRIVATE HDGLTF_TEST_PLUGIN_BAD_VERSION)
add_library(hdgltf_test_plugin_noentry MODULE support/testPlugins.cpp)
foreach(t hdgltf_test_plugin_good hdgltf_test_plugin_badversion hdgltf_test_plugin_noentry)
  target_link_libraries(${t} PRIVATE hdgltf::schema)
  set_target_properties(${t} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
endforeach()

add_executable(hdgltf_unit_tests
  schema/token_test.cpp schema/primPath_test.cpp schema/value_test.cpp schema/meshTopology_test.cpp
  schema/nodeRegistry_test.cpp schema/changeTracker_test.cpp schema/renderIndex_test.cpp schema/engine_test.cpp
  schema/pluginRegistry_test.cpp schema/imageCache_test.cpp cli/manifest_test.cpp
  plugin/gltf/accessorReader_test.cpp plugin/gltf/gltfSceneDelegate_test.cpp plugin/gltf/lenientLoad_test.cpp plugin/gltf/validator_test.cpp plugin/gltf/validatorCorpus_test.cpp plugin/gltf/splitLoad_test.cpp plugin/gltf/coverage_test.cpp plugin/oiio/oiioImageCodec_test.cpp
  render/gl/shaderGen_test.cpp render/gl/ibl_test.cpp render/gl/exactIntegral_test.cpp render/gl/sheen_test.cpp render/gl/textureLevels_test.cpp render/gl/traceMesh_test.cpp render/color/colorConfig_test.cpp render/osd/subdivision_test.cpp)
target_link_libraries(hdgltf_unit_tests PRIVATE hdgltf::schema hdgltf_batch hdgltf_gltf_core hdgltf_gl_core hdgltf_shadergen hdgltf_color hdgltf_osd_core hdgltf_scenegen
  TinyGLTF::TinyGLTF PkgConfig::OIIO draco::draco meshoptimizer::meshoptimizer GTest::gtest_main hdgltf_warnings)
target_compile_definitions(hdgltf_unit_tests PRIVATE
  HDGLTF_TEST_PLUGIN_GOOD_PATH="$<TARGET_FILE:hdgltf_test_plugin_good>"
  HDGLTF_TEST_PLUGIN_BADVERSION_PATH="$<TARGET_FILE:hdgltf_test_plugin_badversion>"
  HDGLTF_TEST_PLUGIN_NOENTRY_PATH="$<TARGET_FILE:hdgltf_test_plugin_noentry>" HDGLTF_PLUGIN_BUILD_DIR="${HDGLTF_PLUGIN_BUILD_DIR}"
  HDGLTF_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus" HDGLTF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(hdgltf_unit_tests hdgltf_test_plugin_good hdgltf_test_plugin_badversion hdgltf_test_plugin_noentry hdOiio)
gtest_discover_tests(hdgltf_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_library(hdgltf_test_support STATIC support/imageCompare.cpp)
target_link_libraries(hdgltf_test_support PUBLIC PkgConfig::OIIO)
target_compile_definitions(hdgltf_test_support PRIVATE
  HDGLTF_BASELINE_DIR="${PROJECT_SOURCE_DIR}/testenv/baselines"
  HDGLTF_TEST_ARTIFACTS_DIR="${PROJECT_BINARY_DIR}/test-artifacts")

add_executable(hdgltf_render_tests render/render_test.cpp render/gl/incrementalSync_test.cpp render/color_test.cpp
  render/gl/brdfStress_test.cpp render/lighting_test.cpp render/exactIbl_test.cpp render/fidelity_test.cpp render/material_test.cpp render/materialExtensions_test.cpp render/convert_test.cpp render/corpus_test.cpp render/largeScene_test.cpp render/variants_test.cpp render/batchReuse_test.cpp support/usdaReader.cpp)
target_link_libraries(hdgltf_render_tests PRIVATE hdgltf_convert hdgltf_harness hdgltf_host hdgltf_io hdgltf_color hdgltf_gl_core hdgltf_gltf_core hdgltf_scenegen
  hdgltf_test_support GTest::gtest_main hdgltf_warnings)
target_compile_definitions(hdgltf_render_tests PRIVATE HDGLTF_PLUGIN_BUILD_DIR="${HDGLTF_PLUGIN_BUILD_DIR}"
  HDGLTF_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus" HDGLTF_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  HDGLTF_KHRONOS_BASELINE_DIR="${PROJECT_SOURCE_DIR}/testenv/baselines/khronos")
add_dependencies(hdgltf_render_tests hdGltf hdGl hdOiio)
gtest_discover_tests(hdgltf_render_tests TEST_FILTER "-RenderCorpus.*:ConvertCorpus.*:Fidelity.*" PROPERTIES LABELS render DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdgltf_render_tests TEST_FILTER "Fidelity.*" PROPERTIES LABELS "fidelity;render" DISCOVERY_TIMEOUT 60)
gtest_discover_tests(hdgltf_render_tests TEST_FILTER "RenderCorpus.*:ConvertCorpus.*" PROPERTIES LABELS "corpus;render" DISCOVERY_TIMEOUT 60)

# The command line as users run it, plugin discovery included.
add_test(NAME cli.commandLine COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh
  $<TARGET_FILE:hdgltf> $<TARGET_FILE:hdgltf_scenegen_tool> $<TARGET_FILE:hdgltf_schema> ${HDGLTF_PLUGIN_BUILD_DIR}
  ${PROJECT_BINARY_DIR}/test-artifacts/cli)
set_tests_properties(cli.commandLine PROPERTIES LABELS "cli;render")

# Install rules and the exported package, checked from a consumer project.
add_test(NAME install.findPackage COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
  ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-artifacts/install
  "$<$<BOOL:${HDGLTF_SANITIZE}>:-fsanitize=address,undefined>")
set_tests_properties(install.findPackage PROPERTIES LABELS "install")

# Google Benchmark: the load's parse and path ordering (tests/bench); a smoke run here.
find_package(benchmark REQUIRED)
add_executable(hdgltf_microbench bench/load_microbench.cpp)
target_link_libraries(hdgltf_microbench PRIVATE hdgltf::schema hdgltf_gltf_core hdgltf_scenegen TinyGLTF::TinyGLTF benchmark::benchmark hdgltf_warnings)
add_dependencies(hdgltf_microbench hdOiio)
add_test(NAME bench.loadMicrobench COMMAND hdgltf_microbench --benchmark_filter=/10000/ --benchmark_min_time=0.01)
set_tests_properties(bench.loadMicrobench PROPERTIES LABELS bench PASS_REGULAR_EXPRESSION "BM_TinygltfSplit/10000")

# The benchmark sweep still runs (a short smoke run; real numbers: docs/benchmarks.md).
add_test(NAME bench.subdivisionSmoke COMMAND hdgltf bench subdivision --max-level 2 --repeats 1
  --plot ${PROJECT_BINARY_DIR}/test-artifacts/bench_subdivision.png)
set_tests_properties(bench.subdivisionSmoke PROPERTIES LABELS bench PASS_REGULAR_EXPRESSION "valence-40 dome \\(CC\\) \\| adaptive \\| 2")

add_test(NAME bench.renderSmoke COMMAND hdgltf bench render --quick --repeats 1 --width 48 --height 48 --reference 16
  --plot ${PROJECT_BINARY_DIR}/test-artifacts/bench_render.png)
set_tests_properties(bench.renderSmoke PROPERTIES LABELS bench PASS_REGULAR_EXPRESSION "\\| alpha modes \\| high \\|")

# The Python module: every example of docs/python.md runs with Debian's /usr/bin/python3.
if(HDGLTF_PYTHON)
  add_test(NAME python.docExamples COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/run_doc_examples.sh
    ${PROJECT_SOURCE_DIR}/docs/python.md $<TARGET_FILE_DIR:hdgltf_python>)
  set_tests_properties(python.docExamples PROPERTIES LABELS "python;render")
  add_test(NAME python.deepHierarchy COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/deep_hierarchy.py)
  set_tests_properties(python.deepHierarchy PROPERTIES LABELS "python;render" ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:hdgltf_python>")
  # Files the specification allows pass validate, render, convert and the Python module.
  add_test(NAME python.lenientFiles COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/lenient_files.py $<TARGET_FILE:hdgltf>)
  set_tests_properties(python.lenientFiles PROPERTIES LABELS "python;cli" ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:hdgltf_python>")
  if(HDGLTF_SANITIZE)
    # An ASan-built module needs the runtime loaded first; the interpreter itself leaks by design.
    # libstdc++ is preloaded too, so ASan's __cxa_throw interceptor resolves (exceptions
    # cross into Python as RuntimeError).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so.6 OUTPUT_VARIABLE stdcxx_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
    set_tests_properties(python.docExamples PROPERTIES ENVIRONMENT "LD_PRELOAD=${asan_lib}:${stdcxx_lib};ASAN_OPTIONS=detect_leaks=0")
  endif()
endif()

# A batch validate over the whole third-party corpus ends with a failure summary and exit 1
# (the corpus holds deliberately broken files); skipped when the corpus is absent.
add_test(NAME corpus.validateBatch COMMAND bash -c
  "corpus='${PROJECT_SOURCE_DIR}/../shared/corpus'; if [ ! -d \"$corpus\" ]; then echo 'corpus absent: skipped'; exit 0; fi; \
   '$<TARGET_FILE:hdgltf>' validate \"$corpus\" -j 2 > '${PROJECT_BINARY_DIR}/test-artifacts/corpus_validate.log' 2>/dev/null; rc=$?; \
   tail -n 40 '${PROJECT_BINARY_DIR}/test-artifacts/corpus_validate.log'; \
   [ $rc -eq 1 ] && grep -Eq '^[0-9]+ files, [0-9]+ valid, [1-9][0-9]* invalid' '${PROJECT_BINARY_DIR}/test-artifacts/corpus_validate.log'")
set_tests_properties(corpus.validateBatch PROPERTIES LABELS "corpus;cli")

# Fuzzing: the loader fuzz target, built with clang in its own tree, runs for 60 s on the
# generated scenes as seeds; any crash, leak, timeout or out-of-memory fails the test.
add_test(NAME fuzz.loader COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh
  ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/fuzz $<TARGET_FILE:hdgltf_scenegen_tool> 60)
set_tests_properties(fuzz.loader PROPERTIES LABELS fuzz TIMEOUT 900)

# The unit suite under AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset's
# settings), built in its own tree so every test run, CI included, runs it.
add_test(NAME sanitize.unitSuite COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/run_unit_asan.sh
  ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/asan-unit)
set_tests_properties(sanitize.unitSuite PROPERTIES LABELS sanitize TIMEOUT 1800)

# Batch jobs on a real Slurm cluster started on this machine (testenv/slurm/cluster.sh):
# a job array against the single-process batch, and a cancelled task resumed. Skipped (not
# passed) only where Slurm cannot start; one cluster at a time.
foreach(case array cancel)
  add_test(NAME slurm.${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_test.sh
    $<TARGET_FILE:hdgltf> $<TARGET_FILE:hdgltf_scenegen_tool> ${PROJECT_SOURCE_DIR}/testenv/slurm
    ${PROJECT_BINARY_DIR}/test-artifacts/slurm-${case} ${case})
  set_tests_properties(slurm.${case} PROPERTIES LABELS "slurm;render" SKIP_RETURN_CODE 77 RESOURCE_LOCK slurm TIMEOUT 600)
endforeach()

# `hdgltf batch`: manifests, failures, identity with `hdgltf render`, resumption, shards.
add_test(NAME cli.batch COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch_test.sh
  $<TARGET_FILE:hdgltf> $<TARGET_FILE:hdgltf_scenegen_tool> ${PROJECT_BINARY_DIR}/test-artifacts/batch)
set_tests_properties(cli.batch PROPERTIES LABELS "cli;render")
# validate --json read back by a reader of the official report shape.
add_test(NAME cli.validateReport COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/validate_report.py $<TARGET_FILE:hdgltf>)
set_tests_properties(cli.validateReport PROPERTIES LABELS cli)

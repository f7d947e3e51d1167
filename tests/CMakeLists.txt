find_package(GTest REQUIRED)
include(GoogleTest)

set(TURBO_MESHES_DIR ${PROJECT_SOURCE_DIR}/meshes)

# One test program per module.
foreach(module geometry layer_surface blade_io blade_surface preset quality ogrid source stack_io map submesh smooth)
    add_executable(test_${module} test_${module}.cpp)
    target_link_libraries(test_${module} PRIVATE turbo::turbo GTest::gtest_main turbo_warnings)
    target_compile_definitions(test_${module} PRIVATE TURBO_MESHES_DIR="${TURBO_MESHES_DIR}")
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60)
endforeach()

# The tools, run as a user runs them.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/cli/expect.sh)
set(BLADE $<TARGET_FILE:turbo-blade>)
set(TMP ${CMAKE_CURRENT_BINARY_DIR}/cli-tmp)
function(cli_test name code pattern)
    add_test(NAME cli.${name} COMMAND ${EXPECT} ${code} ${pattern} ${ARGN})
endfunction()
cli_test(blade.info_rotor88 0 "variation 88\\.00 deg" ${BLADE} --info ${TURBO_MESHES_DIR}/rotor88.blade)
cli_test(blade.info_layers 0 "layers \\(51," ${BLADE} --info ${TURBO_MESHES_DIR}/flared.blade --layers 51 --cluster 0.005)
cli_test(blade.info_cascade 0 "linear cascade" ${BLADE} --info ${TURBO_MESHES_DIR}/cascade.blade)
cli_test(blade.version 0 "libturbo" ${BLADE} --version)
cli_test(blade.help 0 "--preset" ${BLADE} --help)
cli_test(blade.list 0 "rotor88" ${BLADE} --list-presets)
cli_test(blade.unknown_option 1 "unrecognised option" ${BLADE} --frobnicate)
cli_test(blade.unknown_preset 1 "unknown preset 'nope'" ${BLADE} --preset nope)
cli_test(blade.missing_file 1 "nothere.blade: cannot open" ${BLADE} --info nothere.blade)
cli_test(blade.directory 1 "is a directory" ${BLADE} --info ${TURBO_MESHES_DIR})
cli_test(blade.missing_folder 1 "does not exist" ${BLADE} --preset rotor88 -o /nonexistent/dir/r.blade)
cli_test(blade.both_modes 1 "exactly one of" ${BLADE} --preset rotor88 --info x.blade)
cli_test(blade.no_mode 1 "exactly one of" ${BLADE})
cli_test(blade.threads_zero 1 "--threads must be at least 1" ${BLADE} --threads 0 --preset rotor88)
cli_test(blade.bad_layers 1 "--layers" ${BLADE} --info ${TURBO_MESHES_DIR}/rotor88.blade --layers 1)
cli_test(blade.bad_cluster 1 "first layer spacing" ${BLADE} --info ${TURBO_MESHES_DIR}/rotor88.blade --layers 11 --cluster 0.5)
add_test(NAME cli.blade.no_partial_output
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/no_partial_output.sh ${BLADE} ${TMP}/partial)
add_test(NAME cli.blade.presets_match
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/presets_match.sh ${BLADE} ${TURBO_MESHES_DIR} ${TMP}/presets)
add_test(NAME package.find_package_turbo
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${TMP}/consumer)

# Stack tools.
set(SOURCE $<TARGET_FILE:turbo-source>)
set(QUALITY $<TARGET_FILE:turbo-quality>)
set(CONVERT $<TARGET_FILE:turbo-convert>)
set(PLOT $<TARGET_FILE:turbo-plot>)
add_test(NAME cli.stack_tools
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/stack_tools.sh $<TARGET_FILE_DIR:turbo-source> ${TURBO_MESHES_DIR} ${TMP}/stack)
cli_test(source.bad_ogrid 1 "ni must be even" ${SOURCE} ${TURBO_MESHES_DIR}/rotor88.blade --ogrid 8x10 -o ${TMP}/x.om)
cli_test(source.bad_ogrid_syntax 1 "expected NIxNJ" ${SOURCE} ${TURBO_MESHES_DIR}/rotor88.blade --ogrid 120 -o ${TMP}/x.om)
cli_test(source.bad_span 1 "source-span must lie in" ${SOURCE} ${TURBO_MESHES_DIR}/rotor88.blade --source-span 1.5 -o ${TMP}/x.om)
cli_test(source.fat_ogrid 2 "O-grid" ${SOURCE} ${TURBO_MESHES_DIR}/rotor88.blade --first-cell 0.05 -o ${TMP}/x.om)
cli_test(source.bad_unit 1 "unknown unit" ${SOURCE} ${TURBO_MESHES_DIR}/rotor88.blade --first-cell 2furlong -o ${TMP}/x.om)
cli_test(source.no_blade 1 "no blade file" ${SOURCE} -o ${TMP}/x.om)
cli_test(source.bad_blade 1 "cannot open" ${SOURCE} nothere.blade -o ${TMP}/x.om)
cli_test(quality.foreign 1 "neither a libturbo stack" ${QUALITY} ${TURBO_MESHES_DIR}/rotor88.blade)
cli_test(quality.directory 1 "is a directory" ${QUALITY} ${TURBO_MESHES_DIR})
cli_test(convert.needs_off 1 "give -o LAYER.off" ${CONVERT} -i x.om --layer 0 -o x.vtk)
cli_test(plot.bad_extension 1 "unknown picture format" ${PLOT} -i ${TMP}/stack/direct.om -o ${TMP}/p.gif)
set_tests_properties(cli.plot.bad_extension PROPERTIES DEPENDS cli.stack_tools)
add_test(NAME cli.quality.truncated
         COMMAND sh -c "head -c 1000 '${TMP}/stack/direct.om' > '${TMP}/cut.om' && ${EXPECT} 1 'truncated' ${QUALITY} '${TMP}/cut.om'")
set_tests_properties(cli.quality.truncated PROPERTIES DEPENDS cli.stack_tools)

# Mapping.
set(MAP $<TARGET_FILE:turbo-map>)
add_executable(make_bad_stacks cli/make_bad_stacks.cpp)
target_link_libraries(make_bad_stacks PRIVATE turbo::turbo turbo_warnings)
add_test(NAME cli.map_tools
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/map_tools.sh $<TARGET_FILE_DIR:turbo-map> ${TURBO_MESHES_DIR} ${TMP}/map $<TARGET_FILE:make_bad_stacks>)
cli_test(map.bad_method 1 "unknown mapping method 'affine'" ${MAP} --method affine -i ${TURBO_MESHES_DIR}/rotor88.blade)
cli_test(map.not_a_stack 1 "a libturbo stack was expected" ${MAP} ${TURBO_MESHES_DIR}/rotor88.blade -o ${TMP}/x.om)
cli_test(map.missing 1 "cannot open" ${MAP} nothere.om -o ${TMP}/x.om)
cli_test(map.bad_from_layer 1 "layer 60 does not exist" ${MAP} ${TMP}/stack/direct.om --from-layer 60 -o ${TMP}/x.om)
set_tests_properties(cli.map.bad_from_layer PROPERTIES DEPENDS cli.stack_tools)
cli_test(map.unset_from_layer 1 "layer 3 has no interior nodes" ${MAP} ${TMP}/stack/direct.om --from-layer 3 -o ${TMP}/x.om)
set_tests_properties(cli.map.unset_from_layer PROPERTIES DEPENDS cli.stack_tools)

# Smoothing.
set(SMOOTH $<TARGET_FILE:turbo-smooth>)
add_test(NAME cli.smooth_tools
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/smooth_tools.sh $<TARGET_FILE_DIR:turbo-smooth> ${TURBO_MESHES_DIR} ${TMP}/smooth)
cli_test(smooth.bad_iterations 1 "--iterations must not be negative" ${SMOOTH} --iterations -1 ${TURBO_MESHES_DIR}/rotor88.blade)
cli_test(smooth.bad_tolerance 1 "must be non-negative numbers" ${SMOOTH} --tolerance nan ${TURBO_MESHES_DIR}/rotor88.blade)
cli_test(smooth.missing 1 "nothere.om: cannot open" ${SMOOTH} nothere.om -o ${TMP}/x.om)
cli_test(smooth.unknown_option 1 "unrecognised option" ${SMOOTH} --untangle)
cli_test(smooth.missing_folder 1 "does not exist" ${SMOOTH} ${TMP}/stack/direct.om -o /nonexistent/dir/x.om)
set_tests_properties(cli.smooth.missing_folder PROPERTIES DEPENDS cli.stack_tools)

# Benchmarks (not run by ctest): build/tests/bench/bench_source, build/tests/bench/bench_map
find_package(benchmark QUIET)
if(benchmark_FOUND)
    add_executable(bench_source bench/bench_source.cpp)
    set_target_properties(bench_source PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
    target_link_libraries(bench_source PRIVATE turbo::turbo benchmark::benchmark turbo_warnings)
    target_compile_definitions(bench_source PRIVATE TURBO_MESHES_DIR="${TURBO_MESHES_DIR}")
    add_executable(bench_map bench/bench_map.cpp)
    set_target_properties(bench_map PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
    target_link_libraries(bench_map PRIVATE turbo::turbo benchmark::benchmark turbo_warnings)
    target_compile_definitions(bench_map PRIVATE TURBO_MESHES_DIR="${TURBO_MESHES_DIR}")
endif()

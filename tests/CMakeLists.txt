find_package(GTest REQUIRED)
include(GoogleTest)

set(TURBO_MESHES_DIR ${PROJECT_SOURCE_DIR}/meshes)

# One test program per module.
foreach(module geometry layer_surface blade_io blade_surface preset)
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

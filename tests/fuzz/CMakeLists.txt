# Fuzz targets for every reader. In every build each target is linked with replay.cpp
# and replays its seed corpus (tests/fuzz/corpus/NAME) as a test. With TURBO_FUZZ (clang) each
# is also a libFuzzer binary, run for 30 s by ctest (fuzz.NAME); run longer by hand:
#   build-asan/tests/fuzz/fuzz_blade -max_total_time=600 /tmp/corpus tests/fuzz/corpus/blade
set(FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
set(FUZZ_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
foreach(target blade inf off om om_repair)
    set(src fuzz_${target}.cpp)
    set(corpus ${target})
    set(defs "")
    if(target STREQUAL "om_repair")
        # fuzz_om.cpp with the header's checksum repaired before reading.
        set(src fuzz_om.cpp)
        set(corpus om)
        set(defs FUZZ_OM_REPAIR)
    endif()
    add_executable(fuzz_replay_${target} ${src} replay.cpp)
    target_link_libraries(fuzz_replay_${target} PRIVATE turbo::turbo turbo_warnings)
    target_compile_definitions(fuzz_replay_${target} PRIVATE ${defs})
    add_test(NAME fuzz.replay_${target} COMMAND fuzz_replay_${target} ${FUZZ_CORPUS}/${corpus})
    if(NOT TURBO_FUZZ)
        continue()
    endif()
    add_executable(fuzz_${target} ${src})
    target_link_libraries(fuzz_${target} PRIVATE turbo::turbo turbo_warnings)
    target_compile_definitions(fuzz_${target} PRIVATE ${defs})
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    # New inputs go to the work folder; the committed seeds are only read. A finding is written
    # to the work folder as NAME-crash-*, -leak-*, -timeout-* or -oom-*.
    add_test(NAME fuzz.${target}
             COMMAND sh -c "rm -rf '${FUZZ_WORK}/${target}' && mkdir -p '${FUZZ_WORK}/${target}' && exec '$<TARGET_FILE:fuzz_${target}>' -max_total_time=30 -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix='${FUZZ_WORK}/${target}-' '${FUZZ_WORK}/${target}' '${FUZZ_CORPUS}/${corpus}'")
    set_tests_properties(fuzz.${target} PROPERTIES TIMEOUT 120)
endforeach()

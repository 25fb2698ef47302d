# libFuzzer targets (Debian's clang; built in the sanitizer configuration, where every library is
# compiled with -fsanitize=fuzzer-no-link): the journal/recording reader, the SampleBatch decoders
# and a session applying what they decode, a viewer's WebSocket messages, and the whole HTTP side
# of an in-process server. ctest runs each for DEXTWIN_FUZZ_SECONDS from seeds that fuzz_seeds
# writes from real recordings, plus the inputs kept in regressions/<target>/ (a crash found is
# kept there as a test case). Longer runs by hand:
#   build/asan/tests/fuzz/fuzz_http -max_total_time=600 build/asan/tests/fuzz/corpus/http \
#       build/asan/tests/fuzz/seeds/http tests/fuzz/regressions/http
set(DEXTWIN_FUZZ_SECONDS 6 CACHE STRING "Seconds each fuzz target runs in ctest")

add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE dextwin_sim_scene dextwin_sim_process dextwin_warnings)
target_compile_definitions(fuzz_seeds PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")

add_executable(fuzz_recording fuzz_recording.cpp)
target_link_libraries(fuzz_recording PRIVATE dextwin_sim_scene)
add_executable(fuzz_sample_batch fuzz_sample_batch.cpp)
target_link_libraries(fuzz_sample_batch PRIVATE dextwin_sim_scene dextwin_sim_process)
add_executable(fuzz_viewer_message fuzz_viewer_message.cpp)
target_link_libraries(fuzz_viewer_message PRIVATE dextwin_server_internals)
add_executable(fuzz_http fuzz_http.cpp)
target_link_libraries(fuzz_http PRIVATE dextwin_server dextwin_server_client)

set(fuzz_dir ${CMAKE_CURRENT_BINARY_DIR})
add_test(NAME fuzz_seeds COMMAND fuzz_seeds ${fuzz_dir})
set_tests_properties(fuzz_seeds PROPERTIES FIXTURES_SETUP fuzz_seeds LABELS "fuzz")
foreach(target recording sample_batch viewer_message http)
  target_link_libraries(fuzz_${target} PRIVATE dextwin_warnings)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz_${target}
           COMMAND fuzz_${target} -max_total_time=${DEXTWIN_FUZZ_SECONDS} -timeout=150
                   -rss_limit_mb=3072 -print_final_stats=1
                   -artifact_prefix=${fuzz_dir}/crash-${target}-
                   ${fuzz_dir}/corpus/${target} ${fuzz_dir}/seeds/${target}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
  set_tests_properties(fuzz_${target} PROPERTIES FIXTURES_REQUIRED fuzz_seeds LABELS "fuzz"
                       TIMEOUT 600)
endforeach()
# The in-process server's threads go on working between inputs (a session re-meshing), and TBB
# keeps their per-thread state in its own allocator, which LeakSanitizer does not scan: a leak
# check between inputs reports that state as lost. The server's leaks are checked where its
# threads have ended: at the exit of every test that runs dextwin-server under ASan. (libFuzzer's
# own -detect_leaks follows LeakSanitizer's.)
set_property(TEST fuzz_http APPEND PROPERTY ENVIRONMENT
             "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:intercept_tls_get_addr=0")

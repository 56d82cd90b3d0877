# libFuzzer targets (docs/hardening.md): clang only, configured with GEO_FUZZ=ON (geo_core is then
# instrumented with -fsanitize=fuzzer-no-link; GEO_SANITIZE adds ASan and UBSan). scripts/fuzz.sh
# builds and runs them.
foreach(target fuzz_config fuzz_report)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE geo_core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${GEO_WARNINGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# The seed corpora and every input the fuzzer found a bug with, each run once (-runs=0): a
# regression fails the test. libFuzzer's first directory is where it would write new inputs: one
# in this build. (tests/test_fuzz_regressions.cc replays fuzz/regressions/ in every build, too.)
set(GEO_FUZZ_SEEDS_config ${PROJECT_SOURCE_DIR}/experiments/configs)
set(GEO_FUZZ_SEEDS_report)
foreach(kind config report)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/replay/${kind})
  add_test(NAME fuzz_${kind}_replay
           COMMAND fuzz_${kind} -runs=0 ${CMAKE_CURRENT_BINARY_DIR}/replay/${kind}
                   ${GEO_FUZZ_SEEDS_${kind}} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${kind}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${kind})
endforeach()

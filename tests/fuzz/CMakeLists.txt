# libFuzzer targets (clang only): scripts/fuzz builds them into build-fuzz/ with
# AddressSanitizer and UndefinedBehaviorSanitizer and runs each for a bounded time.
foreach(target fuzz_scenario fuzz_particles_csv fuzz_checkpoint)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE tribodem_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# libFuzzer harnesses for every parser of outside input (issue #15). SRATRL_BUILD_FUZZ (the `fuzz` preset: clang-16,
# ASan + UBSan, libraries instrumented with -fsanitize=fuzzer-no-link) builds them for scripts/fuzz.sh; otherwise
# each harness is built with replay_main.cc and CTest runs it over its regression inputs in tests/fuzz-regressions/.
set(SRATRL_FUZZ_HARNESSES env_config override episode_json reference_json family_reference commonroad ngsim_raw
  run_files)
if(SRATRL_WITH_TORCH)
  list(APPEND SRATRL_FUZZ_HARNESSES checkpoint)  # the LibTorch archives (the fuzz-torch preset)
endif()
# LibTorch 1.13's headers do not compile with clang in C++20 (incomplete c10::IValue in std::vector, pytorch#97689),
# so the checkpoint harness is built by GCC (the fuzz-torch preset) and linked with clang's libFuzzer runtime as its
# engine; GCC has no coverage instrumentation that libFuzzer 16 accepts, so it mutates its seeds without feedback.
if(SRATRL_BUILD_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  find_library(SRATRL_LIBFUZZER NAMES clang_rt.fuzzer-x86_64 PATHS /usr/lib/llvm-16/lib/clang/16/lib/linux REQUIRED)
endif()
foreach(h ${SRATRL_FUZZ_HARNESSES})
  if(SRATRL_BUILD_FUZZ AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    add_executable(fuzz_${h} ${h}.cc)
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  elseif(SRATRL_BUILD_FUZZ)
    add_executable(fuzz_${h} ${h}.cc)
    target_link_libraries(fuzz_${h} PRIVATE ${SRATRL_LIBFUZZER})
  else()
    add_executable(fuzz_${h} ${h}.cc replay_main.cc)
    set(dir ${PROJECT_SOURCE_DIR}/tests/fuzz-regressions/${h})
    if(EXISTS ${dir})
      add_test(NAME fuzz_regressions_${h} COMMAND fuzz_${h} ${dir})
      set_tests_properties(fuzz_regressions_${h} PROPERTIES LABELS fuzz)
    endif()
  endif()
  target_link_libraries(fuzz_${h} PRIVATE sratrl::env sratrl::ngsim sratrl::experiments)
  if(h STREQUAL "checkpoint")
    target_link_libraries(fuzz_${h} PRIVATE sratrl::rl)
  endif()
  sratrl_target_options(fuzz_${h})
endforeach()

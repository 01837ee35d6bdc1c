# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets, only with TFG_FUZZ=ON and clang:
#   CC=clang cmake -S firmware -B build/fuzz -DTFG_FUZZ=ON && cmake --build build/fuzz
#   build/fuzz/fuzz/fuzz_dxl_decoder firmware/fuzz/corpus/dxl_decoder   (fuzz for real)
# The top level already adds ASan/UBSan. The same targets also build without libFuzzer through
# standalone_main.c (see tests/core/dxl), so they run in every test run.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TFG_FUZZ=ON needs clang: CC=clang cmake -S firmware -B <dir> -DTFG_FUZZ=ON")
endif()

# Coverage feedback must come from the code under test, not only from the harness.
target_compile_options(tfg_core PRIVATE -fsanitize=fuzzer-no-link)

add_executable(fuzz_dxl_decoder fuzz_dxl_decoder.c)
target_compile_options(fuzz_dxl_decoder PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_dxl_decoder PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_dxl_decoder PRIVATE tfg_core)

# libFuzzer writes new inputs into its first corpus directory: give it a scratch directory,
# emptied before each run so the smoke test is repeatable, and keep the seeds read-only.
set(TFG_FUZZ_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch_dxl_decoder)
add_test(NAME fuzz_dxl_decoder_scratch_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${TFG_FUZZ_SCRATCH})
add_test(NAME fuzz_dxl_decoder_scratch_make
         COMMAND ${CMAKE_COMMAND} -E make_directory ${TFG_FUZZ_SCRATCH})
set_tests_properties(fuzz_dxl_decoder_scratch_clean PROPERTIES FIXTURES_SETUP fuzz_dxl_clean)
set_tests_properties(fuzz_dxl_decoder_scratch_make PROPERTIES
                     FIXTURES_REQUIRED fuzz_dxl_clean FIXTURES_SETUP fuzz_dxl_scratch)
add_test(NAME fuzz_dxl_decoder_smoke
         COMMAND fuzz_dxl_decoder -runs=200000 -seed=1 ${TFG_FUZZ_SCRATCH}
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/dxl_decoder)
set_tests_properties(fuzz_dxl_decoder_smoke PROPERTIES FIXTURES_REQUIRED fuzz_dxl_scratch)

# Host-link frame decoder and message codecs (firmware/core/link), wired the same way.
add_executable(fuzz_link_frame fuzz_link_frame.c)
target_compile_options(fuzz_link_frame PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_link_frame PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_link_frame PRIVATE tfg_core)
set(TFG_FUZZ_LINK_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch_link_frame)
add_test(NAME fuzz_link_frame_scratch_clean
         COMMAND ${CMAKE_COMMAND} -E rm -rf ${TFG_FUZZ_LINK_SCRATCH})
add_test(NAME fuzz_link_frame_scratch_make
         COMMAND ${CMAKE_COMMAND} -E make_directory ${TFG_FUZZ_LINK_SCRATCH})
set_tests_properties(fuzz_link_frame_scratch_clean PROPERTIES FIXTURES_SETUP fuzz_link_clean)
set_tests_properties(fuzz_link_frame_scratch_make PROPERTIES
                     FIXTURES_REQUIRED fuzz_link_clean FIXTURES_SETUP fuzz_link_scratch)
add_test(NAME fuzz_link_frame_smoke
         COMMAND fuzz_link_frame -runs=100000 -seed=1 -max_len=2048 ${TFG_FUZZ_LINK_SCRATCH}
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/link_frame)
set_tests_properties(fuzz_link_frame_smoke PROPERTIES FIXTURES_REQUIRED fuzz_link_scratch)

# Link server command handling (firmware/app/link_srv*.c) against a checking fake grip.
target_compile_options(tfg_app PRIVATE -fsanitize=fuzzer-no-link)
add_executable(fuzz_link_srv fuzz_link_srv.c ${PROJECT_SOURCE_DIR}/tests/app/link_srv_fakes.c)
target_include_directories(fuzz_link_srv PRIVATE ${PROJECT_SOURCE_DIR}/tests/app)
target_compile_options(fuzz_link_srv PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_link_srv PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_link_srv PRIVATE tfg_app tfg_core)
set(TFG_FUZZ_SRV_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch_link_srv)
add_test(NAME fuzz_link_srv_scratch_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${TFG_FUZZ_SRV_SCRATCH})
add_test(NAME fuzz_link_srv_scratch_make
         COMMAND ${CMAKE_COMMAND} -E make_directory ${TFG_FUZZ_SRV_SCRATCH})
set_tests_properties(fuzz_link_srv_scratch_clean PROPERTIES FIXTURES_SETUP fuzz_srv_clean)
set_tests_properties(fuzz_link_srv_scratch_make PROPERTIES
                     FIXTURES_REQUIRED fuzz_srv_clean FIXTURES_SETUP fuzz_srv_scratch)
add_test(NAME fuzz_link_srv_smoke
         COMMAND fuzz_link_srv -runs=50000 -seed=1 -max_len=4096 ${TFG_FUZZ_SRV_SCRATCH}
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/link_srv)
set_tests_properties(fuzz_link_srv_smoke PROPERTIES FIXTURES_REQUIRED fuzz_srv_scratch)

# Boot-time image check (firmware/core/image), wired the same way.
add_executable(fuzz_image_check fuzz_image_check.c)
target_compile_options(fuzz_image_check PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_image_check PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_image_check PRIVATE tfg_core)
set(TFG_FUZZ_IMAGE_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch_image_check)
add_test(NAME fuzz_image_check_scratch_clean
         COMMAND ${CMAKE_COMMAND} -E rm -rf ${TFG_FUZZ_IMAGE_SCRATCH})
add_test(NAME fuzz_image_check_scratch_make
         COMMAND ${CMAKE_COMMAND} -E make_directory ${TFG_FUZZ_IMAGE_SCRATCH})
set_tests_properties(fuzz_image_check_scratch_clean PROPERTIES FIXTURES_SETUP fuzz_image_clean)
set_tests_properties(fuzz_image_check_scratch_make PROPERTIES
                     FIXTURES_REQUIRED fuzz_image_clean FIXTURES_SETUP fuzz_image_scratch)
add_test(NAME fuzz_image_check_smoke
         COMMAND fuzz_image_check -runs=100000 -seed=1 -max_len=4096 ${TFG_FUZZ_IMAGE_SCRATCH}
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/image_check)
set_tests_properties(fuzz_image_check_smoke PROPERTIES FIXTURES_REQUIRED fuzz_image_scratch)

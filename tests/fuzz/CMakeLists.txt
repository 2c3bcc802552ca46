# libFuzzer targets (clang only): cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DTRIGRASP_FUZZ=ON
# then, for example, ./build-fuzz/tests/fuzz/trigrasp_fuzz_readers -max_total_time=600 tests/fuzz/corpus/readers
# (the corpus folders are the seeds; pass a scratch folder first to keep new inputs out of git).
foreach(target readers urdf_hand plan cli report)
  add_executable(trigrasp_fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(trigrasp_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g)
  target_link_options(trigrasp_fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(trigrasp_fuzz_readers PRIVATE trigrasp::io)
target_link_libraries(trigrasp_fuzz_urdf_hand PRIVATE trigrasp::urdf)
target_link_libraries(trigrasp_fuzz_plan PRIVATE trigrasp::ik)
target_link_libraries(trigrasp_fuzz_cli PRIVATE trigrasp::ik)
target_include_directories(trigrasp_fuzz_cli PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_link_libraries(trigrasp_fuzz_report PRIVATE trigrasp::io trigrasp::ik)

# libFuzzer targets for every reader (clang only): configure a separate build with
#   CXX=clang++ cmake -S . -B build-fuzz -DGTR_FUZZ=ON   (scripts/fuzz.sh does it all).
# The whole tree is compiled with ASan + UBSan and fuzzer instrumentation (see top level).
foreach(target smf ascii_tab musicxml)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE gtr::midi gtr::tabs gtr::core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
# compare's TF.js graph-model reader (the Basic Pitch model; its header is private to src/compare).
add_executable(fuzz_tfjs_graph fuzz_tfjs_graph.cpp)
target_link_libraries(fuzz_tfjs_graph PRIVATE gtr::compare gtr::core)
target_include_directories(fuzz_tfjs_graph PRIVATE ${PROJECT_SOURCE_DIR}/src/compare)
target_link_options(fuzz_tfjs_graph PRIVATE -fsanitize=fuzzer)

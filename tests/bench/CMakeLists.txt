# Google Benchmark programs. `cmake --build build --target bench` runs them all (not gated by CI);
# ctest runs each once with a short minimum time under the label `bench-smoke`.
find_package(benchmark REQUIRED)
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS *.cpp)
set(BENCH_RUNS)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE irsim_test_support benchmark::benchmark)
  add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.01)
  set_tests_properties(${name}_smoke PROPERTIES LABELS bench-smoke TIMEOUT 600)
  list(APPEND BENCH_RUNS COMMAND ${name} --benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
endforeach()
add_custom_target(bench ${BENCH_RUNS} USES_TERMINAL)

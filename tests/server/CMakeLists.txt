# tests/server/: unit tests of the server's pure parts (one ctest per test_*.c).
if(TARGET sl_numfmt AND TARGET sl_evaljson)
  sl_unit_tests(LIBS sl_numfmt sl_evaljson)
endif()
# the writer's speed: a benchmark program (not a ctest), `build/tests/server/bench_numfmt [N]`
if(TARGET sl_numfmt)
  add_executable(bench_numfmt bench_numfmt.c)
  target_link_libraries(bench_numfmt PRIVATE sl_numfmt m)
endif()
# the evaluate codec's speed: `build/tests/server/bench_evaljson [FILE] [N] [sweep]`
if(TARGET sl_evaljson)
  add_executable(bench_evaljson bench_evaljson.c)
  target_compile_definitions(bench_evaljson PRIVATE SL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_libraries(bench_evaljson PRIVATE sl_evaljson m)
endif()

# tests/fuzz/: libFuzzer targets, one per parser (fuzz_<name>.c). Built only
# with -DSL_FUZZ=ON and clang; scripts/test.sh runs each for a short time,
# seeded from tests/fuzz/corpus/<name>/ where present.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.c)
set(libs sl_core)
foreach(lib sl_readers sl_pipeline sl_evaljson sl_db)
  if(TARGET ${lib})
    list(PREPEND libs ${lib})
  endif()
endforeach()
foreach(src ${srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${libs})
endforeach()

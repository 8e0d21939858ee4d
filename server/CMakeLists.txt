# server/: the strikelab program. Thin layer: parse, call core or db, reply.
#   cli/   the command line: main.c's command table and one cmd_*.c per command
#   http/  the lab's HTTP service (`strikelab serve`): routes, bodies, auth, jobs
#   .      what both write and read: the one analysis codec (analysis_doc.c),
#          the evaluate codec and each error code's HTTP status (a library so
#          tests and fuzz targets link them), the number writer, the JSON of
#          models, maps, joint centres and events, and the OpenAPI contract.
add_library(sl_evaljson STATIC evaljson.c status_http.c)
target_include_directories(sl_evaljson PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sl_evaljson PUBLIC sl_core sl_numfmt PkgConfig::CJSON)

# the JSON number writer: a library so tests/server can compare it with printf
add_library(sl_numfmt STATIC numfmt.c)
target_include_directories(sl_numfmt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sl_numfmt PUBLIC m)

# the subject's model to and from the database's records: a library so
# tests/server can check the conversion on a real database
if(TARGET sl_db)
  add_library(sl_anthro STATIC anthro.c)
  target_include_directories(sl_anthro PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(sl_anthro PUBLIC sl_db sl_core)
endif()

file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.c ${CMAKE_CURRENT_SOURCE_DIR}/http/*.c)
list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/evaljson.c ${CMAKE_CURRENT_SOURCE_DIR}/status_http.c
  ${CMAKE_CURRENT_SOURCE_DIR}/numfmt.c
  ${CMAKE_CURRENT_SOURCE_DIR}/anthro.c)
add_executable(strikelab ${srcs})
target_include_directories(strikelab PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/cli ${CMAKE_CURRENT_SOURCE_DIR}/http)
target_link_libraries(strikelab PRIVATE sl_evaljson sl_numfmt)
foreach(lib sl_anthro sl_db sl_pipeline sl_synth sl_readers sl_sha256)
  if(TARGET ${lib})
    target_link_libraries(strikelab PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(strikelab PRIVATE sl_core PkgConfig::CJSON m)
if(MHD_FOUND)
  target_link_libraries(strikelab PRIVATE PkgConfig::MHD)
endif()
find_package(Threads REQUIRED)
target_link_libraries(strikelab PRIVATE Threads::Threads)
# MuJoCo (Debian libmujoco-dev), optional: `strikelab bench` times it beside
# the core where it is (bench_mujoco.c), and says it is absent where not.
# Found by its header and library: bookworm's CMake package config names an
# include folder (libqhull_r) the package lacks.
find_path(SL_MUJOCO_INCLUDE mujoco/mujoco.h)
find_library(SL_MUJOCO_LIB mujoco)
if(SL_MUJOCO_INCLUDE AND SL_MUJOCO_LIB)
  target_include_directories(strikelab SYSTEM PRIVATE ${SL_MUJOCO_INCLUDE})
  target_link_libraries(strikelab PRIVATE ${SL_MUJOCO_LIB})
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_mujoco.c PROPERTIES
    COMPILE_DEFINITIONS SL_HAVE_MUJOCO)
endif()

# the lab server (http/, cli/cmd_serve.c): its OpenAPI document is embedded so
# the binary works from any directory; the source tree's web/ is the last
# default for the front end.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/openapi_data.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/openapi_data.c -DNAME=sl_http_openapi_json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake)
target_sources(strikelab PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/openapi_data.c)
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cli/cmd_serve.c PROPERTIES
  COMPILE_DEFINITIONS "SL_SOURCE_WEB=\"${CMAKE_SOURCE_DIR}/web\"")

# the real public trial of the demo data (server/demo/CREDITS.md): embedded
# like the OpenAPI document, so a fresh database gets it from any directory
foreach(pair "RBDS001runT35.c3d:sl_demo_rbds_run" "RBDS001static.c3d:sl_demo_rbds_static")
  string(REPLACE ":" ";" kv "${pair}")
  list(GET kv 0 file)
  list(GET kv 1 name)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${name}.c
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/demo/${file}
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.c -DNAME=${name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/demo/${file} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake)
  target_sources(strikelab PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/${name}.c)
endforeach()
# cmake --install: the program into bin/ (the front end: the top CMakeLists.txt)
include(GNUInstallDirs)
install(TARGETS strikelab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

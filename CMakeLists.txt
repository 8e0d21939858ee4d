# strikelab: impact indicators of running foot strikes.
# Target-based build. Configurations: Release (default), Debug, Sanitize
# (AddressSanitizer + UndefinedBehaviorSanitizer) and Tsan (ThreadSanitizer,
# clang; the server and its HTTP tests), the last two used by the test command.
cmake_minimum_required(VERSION 3.18)
project(strikelab VERSION 0.2.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SL_WERROR "Treat warnings as errors" ON)
option(SL_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes)
# snprintf truncating a long user-supplied name into a fixed error field is
# the intended, safe behaviour; gcc's -Wformat-truncation flags every such call.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-format-truncation)
endif()
if(SL_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L SL_VERSION="${PROJECT_VERSION}")

set(CMAKE_C_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_C_FLAGS_SANITIZE "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_C_FLAGS_TSAN "-O1 -g -fno-omit-frame-pointer -fsanitize=thread")
set(CMAKE_EXE_LINKER_FLAGS_TSAN "-fsanitize=thread")
set(CMAKE_SHARED_LINKER_FLAGS_TSAN "-fsanitize=thread")

if(SL_FUZZ)
  # instrument every library for coverage; fuzz targets add the fuzzer main
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto) # SHA-256 (core/base), db's secrets
pkg_check_modules(MHD IMPORTED_TARGET libmicrohttpd)
pkg_check_modules(SQLITE IMPORTED_TARGET sqlite3)
pkg_check_modules(LIBPQ IMPORTED_TARGET libpq>=14) # optional: PostgreSQL (db/sql_pg.c; 14: pipeline mode)
pkg_check_modules(CMOCKA IMPORTED_TARGET cmocka)

enable_testing()

# cmake --install --prefix P: P/bin/strikelab (server/CMakeLists.txt) and the
# built front end web/dist as P/share/strikelab/web (docker/Dockerfile uses
# both). web/dist is built by vite, not CMake: installed when it is there.
include(GNUInstallDirs)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/web/dist/
        DESTINATION ${CMAKE_INSTALL_DATADIR}/strikelab/web OPTIONAL)
install(CODE "if(NOT EXISTS \"${CMAKE_CURRENT_SOURCE_DIR}/web/dist/index.html\")
  message(STATUS \"web/dist not built (cd web && npm ci && npx vite build): front end not installed\")
endif()")

add_subdirectory(core)
foreach(dir db server bench tests)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# db/: the lab database (SQLite): the only code that speaks SQL. One file per
# entity plus migrations; public header sl_db.h.
if(NOT SQLITE_FOUND)
  message(WARNING "sqlite3 not found: the database and server are not built")
  return()
endif()
pkg_check_modules(ARGON2 REQUIRED IMPORTED_TARGET libargon2)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
find_package(Threads REQUIRED)
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sl_db STATIC ${srcs})
target_include_directories(sl_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sl_db PUBLIC sl_core PkgConfig::SQLITE PkgConfig::ARGON2
  PkgConfig::LIBCRYPTO Threads::Threads)

# db/: the lab database: the only code that speaks SQL. One file per entity
# plus migrations, on the statement interface sql.h with one back end per
# engine (sql_sqlite.c; sql_pg.c + schema_pg.c where libpq is found, which
# defines SL_HAVE_LIBPQ); public header sl_db.h. db knows no mechanics: it
# links sl_base (the error type), never sl_core.
if(NOT SQLITE_FOUND)
  message(WARNING "sqlite3 not found: the database and server are not built")
  return()
endif()
pkg_check_modules(ARGON2 REQUIRED IMPORTED_TARGET libargon2)
pkg_check_modules(LIBCRYPTO REQUIRED IMPORTED_TARGET libcrypto)
find_package(Threads REQUIRED)
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(NOT LIBPQ_FOUND)
  list(REMOVE_ITEM srcs ${CMAKE_CURRENT_SOURCE_DIR}/sql_pg.c ${CMAKE_CURRENT_SOURCE_DIR}/schema_pg.c)
endif()
add_library(sl_db STATIC ${srcs})
target_include_directories(sl_db PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# the core's headers only, for its closed lists' names and values
# (strikelab/lists.h): the db links no core
target_include_directories(sl_db PRIVATE ${CMAKE_SOURCE_DIR}/core/include)
target_link_libraries(sl_db PUBLIC sl_base PkgConfig::SQLITE PkgConfig::ARGON2
  PkgConfig::LIBCRYPTO Threads::Threads)
if(LIBPQ_FOUND)
  target_compile_definitions(sl_db PUBLIC SL_HAVE_LIBPQ)
  target_link_libraries(sl_db PUBLIC PkgConfig::LIBPQ)
else()
  message(STATUS "libpq 14 or newer not found: built without PostgreSQL (apt-get install libpq-dev)")
endif()

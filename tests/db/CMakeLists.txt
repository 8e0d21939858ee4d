# tests/db/: unit tests of the lab database (db/, one ctest per test_*.c).
# test_sql_pg, test_sql_pg_memo, test_schema_pg and test_db_pg need a PostgreSQL cluster (SL_TEST_PG, scripts/pg.sh): it
# skips (77) without one, or fails under CI=true.
if(TARGET sl_db AND CMOCKA_FOUND)
  sl_unit_tests(LIBS sl_db)
  # the engine-independent tests of test_db a second time, on PostgreSQL
  add_test(NAME db/test_db_pg COMMAND db_test_db)
  set_tests_properties(db/test_db_pg PROPERTIES ENVIRONMENT SL_TEST_DB_ENGINE=pg)
  set_tests_properties(db/test_sql_pg db/test_sql_pg_memo db/test_schema_pg db/test_db_pg PROPERTIES
    SKIP_RETURN_CODE 77 LABELS pg)
endif()

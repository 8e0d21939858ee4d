# tests/style/: checks of the house rules that a grep can make.
add_test(NAME style/banned_functions
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_banned.sh ${CMAKE_SOURCE_DIR})
add_test(NAME style/no_allocation_in_kernels
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_no_alloc.sh ${CMAKE_SOURCE_DIR})

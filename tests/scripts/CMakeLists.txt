# CPU only: the check that every program a test calls comes from setup's package list.
add_test(NAME scripts.check_programs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_check_programs.sh ${CMAKE_SOURCE_DIR})
set_tests_properties(scripts.check_programs PROPERTIES TIMEOUT 60)

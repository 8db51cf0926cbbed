# The real binary on bad input: every case exits with its code and names the file/key/line.
add_test(NAME cli.bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_input.sh $<TARGET_FILE:conifer>
                 ${CMAKE_SOURCE_DIR}/tests/bad-input)
set_tests_properties(cli.bad_input PROPERTIES TIMEOUT 300)
add_test(NAME cli.exit_codes_and_help
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.sh $<TARGET_FILE:conifer> ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.exit_codes_and_help PROPERTIES TIMEOUT 300)

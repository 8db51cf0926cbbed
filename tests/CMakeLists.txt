include(GoogleTest)
# One folder of tests per module; each defines its own executables and ctest entries.
set(CONIFER_ONLY_TESTS "" CACHE STRING "Build only these tests/ folders (empty: all)")
file(GLOB test_dirs LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
foreach(dir ${test_dirs})
    if(CONIFER_ONLY_TESTS AND NOT dir IN_LIST CONIFER_ONLY_TESTS)
        continue()
    endif()
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
        add_subdirectory(${dir})
    endif()
endforeach()

# Scheduling on a fresh build tree: `ctest -j` starts the tests it knows to be longest first,
# from Testing/Temporary/CTestCostData.txt, which only exists after a run; without it a clean
# clone (CI) runs them in folder order, so the longest could start last. Seed it once from the
# times of a full run (tests/ctest_costs.txt: name, runs, seconds); ctest then keeps its own.
set(conifer_ctest_costs "${CMAKE_BINARY_DIR}/Testing/Temporary/CTestCostData.txt")
if(NOT EXISTS "${conifer_ctest_costs}")
    file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/Testing/Temporary")
    file(COPY_FILE "${CMAKE_CURRENT_SOURCE_DIR}/ctest_costs.txt" "${conifer_ctest_costs}")
endif()

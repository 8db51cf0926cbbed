# One static library per folder. A folder's CMakeLists defines conifer_<folder>.
# CONIFER_ONLY_MODULES (a developer convenience) limits the build to some folders.
set(CONIFER_ONLY_MODULES "" CACHE STRING "Build only these src/ folders (empty: all)")
foreach(module core image scene terrain lsystem forest world viewer twigtable gl render bench platform)
    if(CONIFER_ONLY_MODULES AND NOT module IN_LIST CONIFER_ONLY_MODULES)
        continue()
    endif()
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
        add_subdirectory(${module})
    endif()
endforeach()
add_subdirectory(app)

# One static library per folder. A folder's CMakeLists defines conifer_<folder>.
foreach(module core scene terrain lsystem forest gl render platform)
    if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt")
        add_subdirectory(${module})
    endif()
endforeach()
add_subdirectory(app)

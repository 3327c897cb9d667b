# One sub-folder per module; each has its own CMakeLists.txt.
file(GLOB _subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(sub ${_subdirs})
  if(IS_DIRECTORY ${sub} AND EXISTS ${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
